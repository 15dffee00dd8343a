#include "eigentrack/firmware/osc.hpp"

#include <cstring>

namespace eigentrack::firmware {

void OscWriter::clear()
{
    size_ = 0;
    ok_ = true;
    inBundle_ = false;
    tags_ = nullptr;
}

void OscWriter::append(const void *bytes, std::size_t n)
{
    if (!ok_) return;
    if (n > capacity_ - size_) {
        ok_ = false;
        return;
    }
    std::memcpy(buffer_ + size_, bytes, n);
    size_ += n;
}

void OscWriter::appendPadded(const char *text)
{
    const std::size_t n = std::strlen(text) + 1;
    append(text, n);
    static const char zeros[4] = {};
    append(zeros, (4 - n % 4) % 4);
}

void OscWriter::appendBigEndian(std::uint32_t value)
{
    const std::uint8_t bytes[4] = {static_cast<std::uint8_t>(value >> 24), static_cast<std::uint8_t>(value >> 16),
                                   static_cast<std::uint8_t>(value >> 8), static_cast<std::uint8_t>(value)};
    append(bytes, 4);
}

void OscWriter::beginBundle()
{
    if (inBundle_ || tags_) ok_ = false;
    inBundle_ = true;
    appendPadded("#bundle");
    appendBigEndian(0);
    appendBigEndian(1);  // time tag 1: "immediately"
}

void OscWriter::endBundle()
{
    if (!inBundle_ || tags_) ok_ = false;
    inBundle_ = false;
}

void OscWriter::beginMessage(const char *address, const char *typeTags)
{
    if (tags_) ok_ = false;
    if (inBundle_) {
        elementStart_ = size_;
        appendBigEndian(0);  // the size, patched by endMessage()
    }
    appendPadded(address);
    char tags[64];
    const std::size_t n = std::strlen(typeTags);
    if (n + 2 > sizeof(tags)) {
        ok_ = false;
        return;
    }
    tags[0] = ',';
    std::memcpy(tags + 1, typeTags, n + 1);
    appendPadded(tags);
    tags_ = typeTags;
}

void OscWriter::nextTag(char expected)
{
    if (!tags_ || *tags_ != expected) {
        ok_ = false;
        return;
    }
    ++tags_;
}

void OscWriter::argument(const char *text)
{
    nextTag('s');
    appendPadded(text);
}

void OscWriter::argument(float value)
{
    nextTag('f');
    std::uint32_t bits;
    std::memcpy(&bits, &value, 4);
    appendBigEndian(bits);
}

void OscWriter::argument(std::int32_t value)
{
    nextTag('i');
    appendBigEndian(static_cast<std::uint32_t>(value));
}

void OscWriter::endMessage()
{
    if (!tags_ || *tags_ != '\0') ok_ = false;
    tags_ = nullptr;
    if (inBundle_ && ok_) {
        const std::uint32_t n = static_cast<std::uint32_t>(size_ - elementStart_ - 4);
        buffer_[elementStart_] = static_cast<std::uint8_t>(n >> 24);
        buffer_[elementStart_ + 1] = static_cast<std::uint8_t>(n >> 16);
        buffer_[elementStart_ + 2] = static_cast<std::uint8_t>(n >> 8);
        buffer_[elementStart_ + 3] = static_cast<std::uint8_t>(n);
    }
}

}  // namespace eigentrack::firmware
