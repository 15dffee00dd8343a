// Inputs the fuzz targets of tests/fuzz found, each with the exact answer
// it must now get (the VMC finding is in firmware_vmc_test.cpp, which links
// the firmware).

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>

#include "eigentrack/json.hpp"
#include "eigentrack/y4m.hpp"

using namespace eigentrack;

namespace {

std::string written(const char *text)
{
    char buffer[256];
    JsonWriter json(buffer, sizeof(buffer));
    json.string(text);
    EXPECT_TRUE(json.status("t").isOk());
    return json.text();
}

std::string parseError(const std::string &text)
{
    auto document = std::make_unique<JsonDocument>();
    return document->parse(text.data(), text.size(), "t.json").message();
}

}  // namespace

// json_fuzz: bytes that are not UTF-8 (a Latin-1 file name, or an error
// message quoting a Y4M tag 'W\xff') went into JSON lines as they were,
// which strict readers (Python's json, jq) refuse. Every byte that is not
// part of a well-formed UTF-8 sequence is now written as \uFFFD.
TEST(FuzzRegression, JsonWriterReplacesBytesThatAreNotUtf8)
{
    EXPECT_EQ(written("bad width tag 'W\xff'"), "\"bad width tag 'W\\uFFFD'\"");
    EXPECT_EQ(written("\xC0\xAF"), "\"\\uFFFD\\uFFFD\"");                  // overlong '/'
    EXPECT_EQ(written("\xED\xA0\x80"), "\"\\uFFFD\\uFFFD\\uFFFD\"");       // a UTF-16 surrogate
    EXPECT_EQ(written("\xF4\x90\x80\x80"), "\"\\uFFFD\\uFFFD\\uFFFD\\uFFFD\"");  // beyond U+10FFFF
    EXPECT_EQ(written("cut \xE2\x82"), "\"cut \\uFFFD\\uFFFD\"");          // a sequence cut short
    EXPECT_EQ(written("\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80"), "\"\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80\"");
}

// json_fuzz: the reader took {"\xff": 1, "\xfe": 2} (not UTF-8), which the
// writer could then not give back. RFC 8259 §8.1: strings are UTF-8.
TEST(FuzzRegression, JsonReaderRefusesStringsThatAreNotUtf8)
{
    EXPECT_EQ(parseError("{\"\xff\": 1}"), "t.json:1:3: byte 0xFF in string is not valid UTF-8");
    EXPECT_EQ(parseError("[\"ab\xC0\xAF\"]"), "t.json:1:5: byte 0xC0 in string is not valid UTF-8");
    EXPECT_EQ(parseError("\"\xED\xA0\x80\""), "t.json:1:2: byte 0xED in string is not valid UTF-8");
    EXPECT_EQ(parseError("\"\xE2\x82\""), "t.json:1:2: byte 0xE2 in string is not valid UTF-8");
    EXPECT_EQ(parseError("\"\xC3\xA9\""), "");
}

// y4m_fuzz: two frames whose FRAME lines differ in length ("FRAME Ixyz",
// then "FRAME W Ixyz"). When the reader first refused to seek once it had
// met the irregular header, it refused frame 1 too, though frame 1 starts
// where arithmetic from the first header puts it; only the frames after
// the irregular one are refused.
TEST(FuzzRegression, Y4mSeeksUpToTheFirstIrregularFrameHeader)
{
    std::string stream = "YUV4MPEG2 W6 H2 F0:0 I? C422\nFRAME Ixyz\n";
    stream.append(24, '\x10');
    stream += "FRAME W Ixyz\n";
    stream.append(1, '\x05');
    stream.append(23, '\x20');
    Y4mReader reader;
    ASSERT_TRUE(reader.openMemory(reinterpret_cast<const std::uint8_t *>(stream.data()), stream.size(), "f.y4m").isOk());
    ASSERT_EQ(reader.frameCount(), 2);
    std::uint8_t pixels[6 * 2] = {};
    const ImageView<std::uint8_t> luma{pixels, 6, 2, 6};
    ASSERT_TRUE(reader.readFrame(luma).isOk());
    ASSERT_TRUE(reader.readFrame(luma).isOk());
    ASSERT_TRUE(reader.seekFrame(1).isOk());
    ASSERT_TRUE(reader.readFrame(luma).isOk());
    EXPECT_EQ(pixels[0], 0x05);
    EXPECT_EQ(reader.seekFrame(2).code(), -ERANGE);
}
