#include "eigentrack/host/png.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace eigentrack::host {
namespace {

const std::array<std::uint32_t, 256> &crcTable()
{
    static const std::array<std::uint32_t, 256> table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t n = 0; n < 256; ++n) {
            std::uint32_t c = n;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[n] = c;
        }
        return t;
    }();
    return table;
}

std::uint32_t crc32(const std::uint8_t *data, std::size_t size, std::uint32_t crc = 0)
{
    const auto &table = crcTable();
    crc = ~crc;
    for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
    return ~crc;
}

void putBigEndian32(std::vector<std::uint8_t> &out, std::uint32_t v)
{
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

void putChunk(std::vector<std::uint8_t> &out, const char type[4], const std::vector<std::uint8_t> &data)
{
    putBigEndian32(out, static_cast<std::uint32_t>(data.size()));
    std::size_t typeStart = out.size();
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), data.begin(), data.end());
    putBigEndian32(out, crc32(out.data() + typeStart, out.size() - typeStart));
}

// A zlib stream of stored (uncompressed) deflate blocks, at most 65535 bytes each.
std::vector<std::uint8_t> zlibStored(const std::vector<std::uint8_t> &raw)
{
    std::vector<std::uint8_t> out = {0x78, 0x01};
    std::size_t position = 0;
    do {
        std::size_t n = std::min<std::size_t>(65535, raw.size() - position);
        bool last = position + n == raw.size();
        out.push_back(last ? 1 : 0);
        out.push_back(static_cast<std::uint8_t>(n));
        out.push_back(static_cast<std::uint8_t>(n >> 8));
        out.push_back(static_cast<std::uint8_t>(~n));
        out.push_back(static_cast<std::uint8_t>(~n >> 8));
        out.insert(out.end(), raw.begin() + position, raw.begin() + position + n);
        position += n;
    } while (position < raw.size());
    std::uint32_t a = 1, b = 0;  // Adler-32
    for (std::uint8_t byte : raw) {
        a = (a + byte) % 65521;
        b = (b + a) % 65521;
    }
    putBigEndian32(out, (b << 16) | a);
    return out;
}

}  // namespace

std::vector<std::uint8_t> encodePng(int width, int height, int channels, const std::uint8_t *pixels)
{
    static const std::uint8_t colourType[] = {0, 0, 4, 2, 6};
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4)
        throw std::runtime_error("PNG: invalid size " + std::to_string(width) + "x" + std::to_string(height) +
                                 "x" + std::to_string(channels));
    const std::size_t rowBytes = static_cast<std::size_t>(width) * channels;
    std::vector<std::uint8_t> raw;
    raw.reserve((rowBytes + 1) * height);
    for (int y = 0; y < height; ++y) {
        raw.push_back(0);  // filter type None
        raw.insert(raw.end(), pixels + y * rowBytes, pixels + (y + 1) * rowBytes);
    }
    std::vector<std::uint8_t> header;
    putBigEndian32(header, static_cast<std::uint32_t>(width));
    putBigEndian32(header, static_cast<std::uint32_t>(height));
    header.insert(header.end(), {8, colourType[channels], 0, 0, 0});

    std::vector<std::uint8_t> file = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    putChunk(file, "IHDR", header);
    putChunk(file, "IDAT", zlibStored(raw));
    putChunk(file, "IEND", {});
    return file;
}

void writePng(const std::string &path, int width, int height, int channels, const std::uint8_t *pixels)
{
    std::vector<std::uint8_t> bytes = encodePng(width, height, channels, pixels);
    std::FILE *file = std::fopen(path.c_str(), "wb");
    if (!file) throw std::runtime_error(path + ": cannot create (" + std::strerror(errno) + ")");
    bool ok = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
    ok = std::fclose(file) == 0 && ok;
    if (!ok) throw std::runtime_error(path + ": write failed");
}

void writePng(const std::string &path, int width, int height, int channels, const std::vector<std::uint8_t> &pixels)
{
    if (pixels.size() != static_cast<std::size_t>(width) * height * channels)
        throw std::runtime_error(path + ": PNG pixel buffer holds " + std::to_string(pixels.size()) +
                                 " bytes, expected " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                                 std::to_string(channels));
    writePng(path, width, height, channels, pixels.data());
}

}  // namespace eigentrack::host
