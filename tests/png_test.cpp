#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

#include "eigentrack/host/png.hpp"
#include "test_data.hpp"

using eigentrack::host::encodePng;

namespace {

// Bitwise CRC-32 (the table-free form), independent of the writer's table.
std::uint32_t referenceCrc(const std::uint8_t *data, std::size_t n)
{
    std::uint32_t crc = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < n; ++i) {
        crc ^= data[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1)));
    }
    return ~crc;
}

std::uint32_t bigEndian(const std::vector<std::uint8_t> &b, std::size_t at)
{
    return (std::uint32_t(b[at]) << 24) | (std::uint32_t(b[at + 1]) << 16) | (std::uint32_t(b[at + 2]) << 8) | b[at + 3];
}

struct Decoded {
    std::uint32_t width = 0, height = 0;
    int bitDepth = 0, colourType = 0;
    std::vector<std::uint8_t> raw;  // filter bytes and pixels
};

// Walks the chunks, checking every CRC, and undoes the stored deflate blocks.
Decoded decode(const std::vector<std::uint8_t> &file)
{
    Decoded d;
    const std::uint8_t signature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    EXPECT_TRUE(std::equal(signature, signature + 8, file.begin()));
    std::vector<std::uint8_t> zlib;
    std::size_t at = 8;
    std::string last;
    while (at + 12 <= file.size()) {
        const std::uint32_t length = bigEndian(file, at);
        const std::string type(file.begin() + at + 4, file.begin() + at + 8);
        EXPECT_EQ(bigEndian(file, at + 8 + length), referenceCrc(&file[at + 4], length + 4)) << type;
        const std::uint8_t *data = &file[at + 8];
        if (type == "IHDR") {
            d.width = bigEndian(file, at + 8);
            d.height = bigEndian(file, at + 12);
            d.bitDepth = data[8];
            d.colourType = data[9];
        } else if (type == "IDAT") {
            zlib.insert(zlib.end(), data, data + length);
        }
        last = type;
        at += 12 + length;
    }
    EXPECT_EQ(at, file.size());
    EXPECT_EQ(last, "IEND");
    EXPECT_EQ(zlib[0], 0x78);
    EXPECT_EQ((zlib[0] * 256 + zlib[1]) % 31, 0);  // zlib header check bits
    std::size_t p = 2;
    for (bool final = false; !final;) {
        final = zlib[p] & 1;
        EXPECT_EQ(zlib[p] >> 1, 0) << "stored block";
        const unsigned n = zlib[p + 1] | (zlib[p + 2] << 8);
        const unsigned complement = zlib[p + 3] | (zlib[p + 4] << 8);
        EXPECT_EQ(n ^ complement, 0xFFFFu);
        d.raw.insert(d.raw.end(), zlib.begin() + p + 5, zlib.begin() + p + 5 + n);
        p += 5 + n;
    }
    std::uint32_t a = 1, b = 0;
    for (std::uint8_t byte : d.raw) a = (a + byte) % 65521, b = (b + a) % 65521;
    EXPECT_EQ(bigEndian(zlib, p), (b << 16) | a);
    EXPECT_EQ(p + 4, zlib.size());
    return d;
}

}  // namespace

TEST(Png, GreyImageRoundTrips)
{
    const std::vector<std::uint8_t> pixels = {0, 50, 100, 150, 200, 250};
    const Decoded d = decode(encodePng(3, 2, 1, pixels.data()));
    EXPECT_EQ(d.width, 3u);
    EXPECT_EQ(d.height, 2u);
    EXPECT_EQ(d.bitDepth, 8);
    EXPECT_EQ(d.colourType, 0);
    EXPECT_EQ(d.raw, (std::vector<std::uint8_t>{0, 0, 50, 100, 0, 150, 200, 250}));
}

TEST(Png, LargeRgbImageSpansSeveralBlocks)
{
    const int w = 200, h = 150;  // 90 kB of RGB: two stored blocks
    std::vector<std::uint8_t> pixels(w * h * 3);
    for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<std::uint8_t>(i * 7 + i / 1000);
    const Decoded d = decode(encodePng(w, h, 3, pixels.data()));
    EXPECT_EQ(d.colourType, 2);
    ASSERT_EQ(d.raw.size(), static_cast<std::size_t>(h * (w * 3 + 1)));
    for (int y = 0; y < h; ++y) {
        EXPECT_EQ(d.raw[y * (w * 3 + 1)], 0);
        EXPECT_TRUE(std::equal(pixels.begin() + y * w * 3, pixels.begin() + (y + 1) * w * 3,
                               d.raw.begin() + y * (w * 3 + 1) + 1));
    }
}

TEST(Png, WritesTheFileAndRejectsBadSizes)
{
    const std::string dir = eigentrack::test::makeTempDir("png");
    const std::vector<std::uint8_t> pixels(4 * 4 * 4, 9);
    eigentrack::host::writePng(dir + "/a.png", 4, 4, 4, pixels);
    std::ifstream in(dir + "/a.png", std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(bytes, encodePng(4, 4, 4, pixels.data()));
    EXPECT_THROW(eigentrack::host::writePng(dir + "/b.png", 5, 4, 4, pixels), std::runtime_error);
    EXPECT_THROW(encodePng(0, 4, 1, pixels.data()), std::runtime_error);
    EXPECT_THROW(eigentrack::host::writePng(dir + "/no/such/dir/c.png", 4, 4, 4, pixels), std::runtime_error);
}
