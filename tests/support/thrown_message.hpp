#pragma once
// The host tools report bad input by throwing std::runtime_error; tests
// compare its message.

#include <stdexcept>
#include <string>
#include <utility>

namespace eigentrack::test {

// The message f() throws as std::runtime_error, or "no error".
template <typename F>
std::string errorOf(F &&f)
{
    try {
        std::forward<F>(f)();
    } catch (const std::runtime_error &e) {
        return e.what();
    }
    return "no error";
}

}  // namespace eigentrack::test
