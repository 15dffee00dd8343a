#pragma once
// Open Sound Control 1.0 encoding into a caller's fixed buffer: messages
// (address, type tags, int32/float32/string arguments, each padded to four
// bytes, big-endian) and one bundle ("#bundle", a time tag, then each
// element as a big-endian int32 size and its bytes). What the VMC protocol
// needs, nothing more. The first problem (the buffer is full, a call out of
// order) is kept and reported by isOk(); the bytes are then incomplete.

#include <cstddef>
#include <cstdint>

namespace eigentrack::firmware {

class OscWriter {
public:
    OscWriter(std::uint8_t *buffer, std::size_t capacity) : buffer_(buffer), capacity_(capacity) {}

    // A bundle with the "immediately" time tag (1); messages added until
    // endBundle() are its elements.
    void beginBundle();
    void endBundle();

    // A message: its address and its type tags ("sfffffff": string and
    // floats), then exactly one argument call per tag.
    void beginMessage(const char *address, const char *typeTags);
    void argument(const char *text);
    void argument(float value);
    void argument(std::int32_t value);
    void endMessage();

    bool isOk() const { return ok_; }
    std::size_t size() const { return size_; }
    const std::uint8_t *data() const { return buffer_; }
    void clear();

private:
    void append(const void *bytes, std::size_t n);
    void appendPadded(const char *text);  // with its NUL, to a multiple of 4
    void appendBigEndian(std::uint32_t value);
    void nextTag(char expected);

    std::uint8_t *buffer_;
    std::size_t capacity_;
    std::size_t size_ = 0;
    bool ok_ = true;
    bool inBundle_ = false;
    std::size_t elementStart_ = 0;  // where the element's size goes
    const char *tags_ = nullptr;    // the tags still to be written
};

}  // namespace eigentrack::firmware
