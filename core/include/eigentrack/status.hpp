#pragma once
// Errors by value: a negative errno code and a message that names the file
// and the place (line, byte offset, frame) where the problem is. The core is
// built without exceptions; every fallible call returns Status or Expected<T>.

#include <cerrno>
#include <cstdarg>
#include <utility>

#include "eigentrack/capacity.hpp"

namespace eigentrack {

class [[nodiscard]] Status {
public:
    Status() = default;  // success

    static Status ok() { return Status(); }
    // code is a positive errno value (EINVAL, ENOENT, ERANGE, ...); it is
    // stored negated, the libcamera way.
    static Status error(int code, const char *format, ...)
        __attribute__((format(printf, 2, 3)));
    static Status errorv(int code, const char *format, va_list args);

    bool isOk() const { return code_ == 0; }
    explicit operator bool() const { return isOk(); }
    int code() const { return code_; }  // 0 or negative errno
    const char *message() const { return message_; }

private:
    int code_ = 0;
    char message_[kMaxStatusMessage] = {};
};

// A value or the Status that explains why there is none. T must be
// default-constructible; it is stored inline (no heap).
template <typename T>
class [[nodiscard]] Expected {
public:
    // cppcheck-suppress noExplicitConstructor ; implicit by design: `return value;`
    Expected(T value) : value_(std::move(value)) {}          // NOLINT: implicit by design
    // cppcheck-suppress noExplicitConstructor ; implicit by design: `return status;`
    Expected(Status status) : status_(std::move(status)) {}  // NOLINT: implicit by design

    bool isOk() const { return status_.isOk(); }
    explicit operator bool() const { return isOk(); }
    const Status &status() const { return status_; }
    T &value() { return value_; }
    const T &value() const { return value_; }
    T &operator*() { return value_; }
    const T &operator*() const { return value_; }
    T *operator->() { return &value_; }
    const T *operator->() const { return &value_; }

private:
    T value_{};
    Status status_;
};

}  // namespace eigentrack

// Propagate a failed Status to the caller.
#define ET_TRY(expr)                                  \
    do {                                              \
        ::eigentrack::Status et_status_ = (expr);     \
        if (!et_status_.isOk()) return et_status_;    \
    } while (0)
