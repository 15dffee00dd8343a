#include "eigentrack/y4m.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "test_data.hpp"

using namespace eigentrack;

namespace {

std::string readBytes(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::uint8_t pattern(int frame, int plane, std::size_t i)
{
    return static_cast<std::uint8_t>(frame * 37 + plane * 101 + i * 7);
}

// A Y4M stream: header, then `frames` frames of `frameBytes` patterned bytes.
std::string makeStream(const std::string &header, int frames, std::size_t frameBytes)
{
    std::string s = header;
    for (int f = 0; f < frames; ++f) {
        s += "FRAME\n";
        for (std::size_t i = 0; i < frameBytes; ++i) s += static_cast<char>(pattern(f, 0, i));
    }
    return s;
}

Status openString(Y4mReader &reader, const std::string &bytes, const char *name = "t.y4m")
{
    return reader.openMemory(reinterpret_cast<const std::uint8_t *>(bytes.data()), bytes.size(), name);
}

struct Plane {
    std::vector<std::uint8_t> pixels;
    int width, height;
    Plane(int w, int h) : pixels(static_cast<std::size_t>(w) * h), width(w), height(h) {}
    ImageView<std::uint8_t> view() { return ImageView<std::uint8_t>(pixels.data(), width, height); }
    ImageView<const std::uint8_t> cview() const { return ImageView<const std::uint8_t>(pixels.data(), width, height); }
    void fill(int frame, int plane)
    {
        for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = pattern(frame, plane, i);
    }
};

}  // namespace

class Y4mRoundTrip : public ::testing::TestWithParam<Y4mColour> {};

TEST_P(Y4mRoundTrip, WritesAndReadsBackEveryFrame)
{
    const Y4mColour colour = GetParam();
    const int w = 33, h = 17;  // odd: chroma sizes round up
    int cw = 0, ch = 0;
    y4mChromaSize(colour, w, h, cw, ch);
    const std::string path = test::makeTempDir("y4m") + "/clip.y4m";

    Y4mWriter writer;
    ASSERT_TRUE(writer.open(path.c_str(), w, h, 30000, 1001, colour).isOk());
    Plane y(w, h), u(cw, ch), v(cw, ch);
    for (int f = 0; f < 3; ++f) {
        y.fill(f, 0);
        u.fill(f, 1);
        v.fill(f, 2);
        ASSERT_TRUE(writer.writeFrameYuv(y.cview(), u.cview(), v.cview()).isOk());
    }
    ASSERT_TRUE(writer.close().isOk());
    EXPECT_EQ(writer.framesWritten(), 3);

    Y4mReader reader;
    ASSERT_TRUE(reader.open(path.c_str()).isOk());
    EXPECT_EQ(reader.width(), w);
    EXPECT_EQ(reader.height(), h);
    EXPECT_EQ(reader.colour(), colour);
    EXPECT_EQ(reader.frameRateNum(), 30000);
    EXPECT_EQ(reader.frameRateDen(), 1001);
    EXPECT_EQ(reader.frameCount(), 3);
    EXPECT_EQ(reader.frameDataBytes(), w * h + 2 * cw * ch);
    EXPECT_EQ(static_cast<std::int64_t>(readBytes(path).size()), reader.headerBytes() + 3 * (6 + reader.frameDataBytes()));
    Plane luma(w, h);
    for (int f = 0; f < 3; ++f) {
        Status s = reader.readFrame(luma.view());
        ASSERT_TRUE(s.isOk()) << s.message();
        y.fill(f, 0);
        EXPECT_EQ(luma.pixels, y.pixels) << "frame " << f;
    }
    Status end = reader.readFrame(luma.view());
    EXPECT_TRUE(isEndOfStream(end)) << end.message();
    EXPECT_TRUE(isEndOfStream(reader.readFrame(luma.view())));  // and stays there
}

std::string colourName(const ::testing::TestParamInfo<Y4mColour> &info)
{
    static const char *const names[] = {"Mono", "Yuv420", "Yuv422", "Yuv444"};
    return names[static_cast<int>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(Colours, Y4mRoundTrip,
                         ::testing::Values(Y4mColour::Mono, Y4mColour::Yuv420, Y4mColour::Yuv422, Y4mColour::Yuv444),
                         colourName);

TEST(Y4mWriter, WritesTheHeaderFfmpegWrites)
{
    const std::string dir = test::makeTempDir("y4m");
    const struct {
        Y4mColour colour;
        const char *header;
    } cases[] = {
        {Y4mColour::Mono, "YUV4MPEG2 W4 H2 F25:1 Ip A1:1 Cmono XCOLORRANGE=FULL\n"},
        {Y4mColour::Yuv420, "YUV4MPEG2 W4 H2 F25:1 Ip A1:1 C420jpeg XYSCSS=420JPEG XCOLORRANGE=FULL\n"},
        {Y4mColour::Yuv422, "YUV4MPEG2 W4 H2 F25:1 Ip A1:1 C422 XYSCSS=422 XCOLORRANGE=FULL\n"},
        {Y4mColour::Yuv444, "YUV4MPEG2 W4 H2 F25:1 Ip A1:1 C444 XYSCSS=444 XCOLORRANGE=FULL\n"},
    };
    for (const auto &c : cases) {
        const std::string path = dir + "/h.y4m";
        Y4mWriter writer;
        ASSERT_TRUE(writer.open(path.c_str(), 4, 2, 25, 1, c.colour).isOk());
        ASSERT_TRUE(writer.close().isOk());
        EXPECT_EQ(readBytes(path), c.header);
    }
}

TEST(Y4mWriter, LumaOnlyFramesGetGreyChroma)
{
    const std::string path = test::makeTempDir("y4m") + "/grey.y4m";
    Y4mWriter writer;
    ASSERT_TRUE(writer.open(path.c_str(), 3, 3, 10, 1, Y4mColour::Yuv420).isOk());
    Plane y(3, 3);
    y.fill(0, 0);
    ASSERT_TRUE(writer.writeFrame(y.cview()).isOk());
    ASSERT_TRUE(writer.close().isOk());
    const std::string bytes = readBytes(path);
    const std::size_t data = bytes.find("FRAME\n") + 6;
    ASSERT_EQ(bytes.size(), data + 9 + 2 * 2 * 2);
    EXPECT_EQ(bytes.compare(data, 9, std::string(y.pixels.begin(), y.pixels.end())), 0);
    EXPECT_EQ(bytes.substr(data + 9), std::string(8, static_cast<char>(128)));
}

TEST(Y4mWriter, RefusesMismatchedPlanesAndUnwritablePaths)
{
    const std::string dir = test::makeTempDir("y4m");
    Y4mWriter writer;
    Status s = writer.open((dir + "/no/such/dir.y4m").c_str(), 4, 2, 25, 1, Y4mColour::Mono);
    EXPECT_FALSE(s.isOk());
    EXPECT_NE(std::strstr(s.message(), "/no/such/dir.y4m: cannot create"), nullptr) << s.message();
    ASSERT_TRUE(writer.open((dir + "/a.y4m").c_str(), 4, 2, 25, 1, Y4mColour::Yuv420).isOk());
    Plane y(4, 2), small(1, 1);
    s = writer.writeFrameYuv(y.cview(), small.cview(), small.cview());
    EXPECT_EQ(s.code(), -EINVAL);
    EXPECT_NE(std::strstr(s.message(), "expected 2 x 1"), nullptr) << s.message();
    EXPECT_EQ(writer.writeFrame(small.cview()).code(), -EINVAL);
    EXPECT_EQ(writer.open((dir + "/b.y4m").c_str(), 0, 2, 25, 1, Y4mColour::Mono).code(), -EINVAL);
    EXPECT_EQ(writer.open((dir + "/b.y4m").c_str(), 4, 2, 25, 0, Y4mColour::Mono).code(), -EINVAL);
}

TEST(Y4mReader, AcceptsEveryTagFfmpegWrites)
{
    const std::string header = "YUV4MPEG2 W4 H2 F30000:1001 Ip A1:1 C420jpeg XYSCSS=420JPEG XCOLORRANGE=FULL\n";
    std::string stream = header + "FRAME Ixyz XFOO=1\n" + std::string(8 + 2 * 2, 'a');
    Y4mReader reader;
    Status s = openString(reader, stream);
    ASSERT_TRUE(s.isOk()) << s.message();
    EXPECT_EQ(reader.width(), 4);
    EXPECT_EQ(reader.height(), 2);
    EXPECT_NEAR(reader.frameRate(), 29.97, 1e-3);
    EXPECT_STREQ(reader.colourTag(), "420jpeg");
    EXPECT_EQ(reader.headerBytes(), static_cast<std::int64_t>(header.size()));
    EXPECT_EQ(reader.frameCount(), 1);
    Plane luma(4, 2);
    ASSERT_TRUE(reader.readFrame(luma.view()).isOk());
    EXPECT_EQ(luma.pixels, std::vector<std::uint8_t>(8, 'a'));
    EXPECT_TRUE(isEndOfStream(reader.readFrame(luma.view())));
}

TEST(Y4mReader, ColourSpacesSetTheChromaSize)
{
    const struct {
        const char *tag;
        Y4mColour colour;
        int frameBytes;  // 5 × 3 luma
    } cases[] = {
        {" C420jpeg", Y4mColour::Yuv420, 15 + 2 * 3 * 2}, {" C420mpeg2", Y4mColour::Yuv420, 27},
        {" C420paldv", Y4mColour::Yuv420, 27},            {" C420", Y4mColour::Yuv420, 27},
        {"", Y4mColour::Yuv420, 27},                       {" C422", Y4mColour::Yuv422, 15 + 2 * 3 * 3},
        {" C444", Y4mColour::Yuv444, 45},                  {" Cmono", Y4mColour::Mono, 15},
    };
    for (const auto &c : cases) {
        const std::string stream = makeStream(std::string("YUV4MPEG2 W5 H3 F25:1") + c.tag + "\n", 2, c.frameBytes);
        Y4mReader reader;
        Status s = openString(reader, stream);
        ASSERT_TRUE(s.isOk()) << c.tag << ": " << s.message();
        EXPECT_EQ(reader.colour(), c.colour) << c.tag;
        EXPECT_EQ(reader.frameDataBytes(), c.frameBytes) << c.tag;
        EXPECT_EQ(reader.frameCount(), 2) << c.tag;
        Plane luma(5, 3);
        ASSERT_TRUE(reader.readFrame(luma.view()).isOk());
        ASSERT_TRUE(reader.readFrame(luma.view()).isOk()) << c.tag;
        EXPECT_EQ(luma.pixels[14], pattern(1, 0, 14));
        EXPECT_TRUE(isEndOfStream(reader.readFrame(luma.view()))) << c.tag;
    }
}

TEST(Y4mReader, FrameRateDefaultsToFfmpegs)
{
    for (const char *header : {"YUV4MPEG2 W2 H2 Cmono\n", "YUV4MPEG2 W2 H2 F0:0 Cmono I?\n"}) {
        Y4mReader reader;
        ASSERT_TRUE(openString(reader, header).isOk()) << header;
        EXPECT_EQ(reader.frameRateNum(), 25);
        EXPECT_EQ(reader.frameRateDen(), 1);
        EXPECT_EQ(reader.frameCount(), 0);
    }
}

TEST(Y4mReader, RefusesInterlacedVideo)
{
    for (const char *tag : {"It", "Ib", "Im"}) {
        const std::string header = std::string("YUV4MPEG2 W4 H2 F25:1 ") + tag + " A1:1 C420jpeg\n";
        Y4mReader reader;
        Status s = openString(reader, header);
        EXPECT_EQ(s.code(), -ENOTSUP);
        EXPECT_EQ(std::string(s.message()),
                  std::string("t.y4m: interlaced video ('") + tag + "' at byte 22) is not supported; progressive only");
        EXPECT_FALSE(reader.isOpen());
    }
}

TEST(Y4mReader, HeaderErrorsNameTheByteOffset)
{
    const struct {
        std::string stream;
        const char *message;
    } cases[] = {
        {"", "t.y4m: not a YUV4MPEG2 stream: it ends at byte 0"},
        {"YUV4MPEG3 W4 H2\n", "t.y4m: not a YUV4MPEG2 stream: byte 8 is 0x33, expected '2'"},
        {"YUV4MPEG2W4 H2\n", "t.y4m: not a YUV4MPEG2 stream: byte 9 is 0x57, expected a space"},
        {"YUV4MPEG2 W4 H2", "t.y4m: stream header truncated at byte 15"},
        {"YUV4MPEG2 W4\x01 H2\n", "t.y4m: unexpected byte 0x01 at byte 12 of the stream header"},
        {"YUV4MPEG2 W4 Q7 H2\n", "t.y4m: unknown header tag 'Q7' at byte 13"},
        {"YUV4MPEG2 W4 H2 C420p10 XYSCSS=420P10\n",
         "t.y4m: colour space 'C420p10' at byte 16 is not supported (8-bit 420jpeg, 420mpeg2, 420paldv, 420, 422, "
         "444, mono)"},
        {"YUV4MPEG2 W10000 H2\n", "t.y4m: width 10000 (byte 10) exceeds kMaxImageWidth = 640"},
        {"YUV4MPEG2 W640 H481\n", "t.y4m: height 481 (byte 15) exceeds kMaxImageHeight = 480"},
        {"YUV4MPEG2 Wabc H2\n", "t.y4m: bad width tag 'Wabc' at byte 10"},
        {"YUV4MPEG2 W0 H2\n", "t.y4m: bad width tag 'W0' at byte 10"},
        {"YUV4MPEG2 W99999999999 H2\n", "t.y4m: width 99999999999 (byte 10) exceeds kMaxImageWidth = 640"},
        {"YUV4MPEG2 W4 H2 F25\n", "t.y4m: bad frame rate tag 'F25' at byte 16"},
        {"YUV4MPEG2 W4 H2 F25:0\n", "t.y4m: bad frame rate tag 'F25:0' at byte 16"},
        {"YUV4MPEG2 W4 H2 Ix\n", "t.y4m: bad interlacing tag 'Ix' at byte 16"},
        {"YUV4MPEG2 H2\n", "t.y4m: stream header has no W (width) tag"},
        {"YUV4MPEG2 W2\n", "t.y4m: stream header has no H (height) tag"},
        {"YUV4MPEG2 W4 H2 C" + std::string(70, '4') + "\n",
         "t.y4m: header tag at byte 16 is longer than kMaxY4mTagLength = 64 bytes"},
        {"YUV4MPEG2 W4 H2 X" + std::string(20000, 'x') + "\n",
         "t.y4m: stream header has no end of line within kMaxLineLength = 16384 bytes"},
    };
    for (const auto &c : cases) {
        Y4mReader reader;
        Status s = openString(reader, c.stream);
        EXPECT_FALSE(s.isOk());
        EXPECT_STREQ(s.message(), c.message);
        EXPECT_FALSE(reader.isOpen());
    }
}

TEST(Y4mReader, CutAtEveryByteReadsTheWholeFramesThenReportsWhere)
{
    const std::string header = "YUV4MPEG2 W4 H2 F25:1 C420jpeg\n";
    const int frameBytes = 8 + 2 * 2 * 1;
    const int stride = 6 + frameBytes;
    const std::string full = makeStream(header, 3, frameBytes);
    const std::string dir = test::makeTempDir("y4m");
    for (std::size_t cut = header.size(); cut <= full.size(); ++cut) {
        const std::string bytes = full.substr(0, cut);
        const int whole = static_cast<int>((cut - header.size()) / stride);
        const int partial = static_cast<int>((cut - header.size()) % stride);
        const std::string path = dir + "/cut.y4m";
        test::writeFile(path, bytes);
        for (bool fromFile : {false, true}) {
            SCOPED_TRACE(testing::Message() << "cut at byte " << cut << (fromFile ? " (file)" : " (memory)"));
            Y4mReader reader;
            ASSERT_TRUE((fromFile ? reader.open(path.c_str()) : openString(reader, bytes, path.c_str())).isOk());
            EXPECT_EQ(reader.frameCount(), whole);
            Plane luma(4, 2);
            for (int f = 0; f < whole; ++f) {
                Status s = reader.readFrame(luma.view());
                ASSERT_TRUE(s.isOk()) << s.message();
                EXPECT_EQ(luma.pixels[7], pattern(f, 0, 7));
            }
            Status s = reader.readFrame(luma.view());
            if (partial == 0) {
                EXPECT_TRUE(isEndOfStream(s)) << s.message();
            } else if (partial < 6) {
                EXPECT_EQ(std::string(s.message()),
                          path + ": frame " + std::to_string(whole) + " header truncated at byte " + std::to_string(cut));
            } else {
                EXPECT_EQ(std::string(s.message()), path + ": frame " + std::to_string(whole) + " truncated at byte " +
                                                        std::to_string(cut) + " (expected 12 bytes of frame data)");
            }
        }
    }
}

TEST(Y4mReader, TruncatedFrameMessageAtFullSize)
{
    const std::string header = "YUV4MPEG2 W320 H240 F25:1 Ip C420jpeg\n";
    const std::string full = makeStream(header, 3, 115200);
    const std::size_t cut = header.size() + (6 + 115200) + 6 + 100000;  // inside frame 1's chroma
    const std::string path = test::makeTempDir("y4m") + "/clip.y4m";
    test::writeFile(path, full.substr(0, cut));
    Y4mReader reader;
    ASSERT_TRUE(reader.open(path.c_str()).isOk());
    static std::uint8_t pixels[320 * 240];
    ImageView<std::uint8_t> luma(pixels, 320, 240);
    ASSERT_TRUE(reader.readFrame(luma).isOk());
    Status s = reader.readFrame(luma);
    EXPECT_EQ(std::string(s.message()),
              path + ": frame 1 truncated at byte " + std::to_string(cut) + " (expected 115200 bytes of frame data)");
}

TEST(Y4mReader, CorruptedFrameMarkerNamesTheByte)
{
    const std::string header = "YUV4MPEG2 W4 H2 Cmono\n";
    const std::size_t frame2 = header.size() + 2 * (6 + 8);
    const struct {
        std::size_t offset;
        char byte;
        const char *what;
    } cases[] = {{frame2 + 4, 'X', "0x58"}, {frame2, 'f', "0x66"}, {frame2 + 5, 'Z', "0x5a"}};
    for (const auto &c : cases) {
        std::string stream = makeStream(header, 3, 8);
        stream[c.offset] = c.byte;
        Y4mReader reader;
        ASSERT_TRUE(openString(reader, stream).isOk());
        Plane luma(4, 2);
        ASSERT_TRUE(reader.readFrame(luma.view()).isOk());
        ASSERT_TRUE(reader.readFrame(luma.view()).isOk());
        Status s = reader.readFrame(luma.view());
        EXPECT_EQ(s.code(), -EINVAL);
        EXPECT_EQ(std::string(s.message()), "t.y4m: frame 2: bad FRAME marker at byte " + std::to_string(c.offset) +
                                                " (" + c.what + "; the frame starts at byte " + std::to_string(frame2) + ")");
    }
}

TEST(Y4mReader, SeeksByArithmetic)
{
    const std::string stream = makeStream("YUV4MPEG2 W4 H2 C444\n", 4, 24);
    const std::string path = test::makeTempDir("y4m") + "/seek.y4m";
    test::writeFile(path, stream);
    for (bool fromFile : {false, true}) {
        Y4mReader reader;
        ASSERT_TRUE((fromFile ? reader.open(path.c_str()) : openString(reader, stream)).isOk());
        ASSERT_EQ(reader.frameCount(), 4);
        Plane luma(4, 2);
        for (int f : {2, 0, 1, 3}) {
            ASSERT_TRUE(reader.seekFrame(f).isOk());
            EXPECT_EQ(reader.nextFrameIndex(), f);
            ASSERT_TRUE(reader.readFrame(luma.view()).isOk());
            EXPECT_EQ(luma.pixels[3], pattern(f, 0, 3)) << "frame " << f;
        }
        EXPECT_TRUE(isEndOfStream(reader.readFrame(luma.view())));
        Status s = reader.seekFrame(4);
        EXPECT_EQ(s.code(), -ERANGE);
        EXPECT_NE(std::strstr(s.message(), "frame 4 out of range (the video has 4 frames)"), nullptr) << s.message();
        EXPECT_EQ(reader.seekFrame(-1).code(), -ERANGE);
    }
}

TEST(Y4mReader, RefusesToSeekPastAFrameHeaderOfAnotherLength)
{
    // Frame 1 carries a parameter ("FRAME Ixyz\n"), so the frames after it
    // are no longer where arithmetic from the first header puts them.
    std::string stream = makeStream("YUV4MPEG2 W4 H2 C444\n", 3, 24);
    const std::size_t frame1 = std::string("YUV4MPEG2 W4 H2 C444\n").size() + 6 + 24;
    ASSERT_EQ(stream.compare(frame1, 6, "FRAME\n"), 0);
    stream.replace(frame1, 6, "FRAME Ixyz\n");
    Y4mReader reader;
    ASSERT_TRUE(openString(reader, stream).isOk());
    Plane luma(4, 2);
    for (int f = 0; f < 3; ++f) {
        ASSERT_TRUE(reader.readFrame(luma.view()).isOk()) << "frame " << f;
        EXPECT_EQ(luma.pixels[3], pattern(f, 0, 3)) << "frame " << f;
    }
    // Frames 0 and 1 are still where arithmetic puts them; frame 2 is not.
    for (int f : {1, 0}) {
        ASSERT_TRUE(reader.seekFrame(f).isOk()) << "frame " << f;
        ASSERT_TRUE(reader.readFrame(luma.view()).isOk()) << "frame " << f;
        EXPECT_EQ(luma.pixels[3], pattern(f, 0, 3)) << "frame " << f;
    }
    const Status s = reader.seekFrame(2);
    EXPECT_EQ(s.code(), -EINVAL);
    EXPECT_NE(std::strstr(s.message(), "t.y4m: cannot seek to frame 2: frame 1's header is not 6 bytes long"),
              nullptr)
        << s.message();
}

TEST(Y4mReader, ReadsFromAPipe)
{
    const std::string stream = makeStream("YUV4MPEG2 W40 H20 F25:1 C420mpeg2\n", 3, 800 + 2 * 200);
    const std::string path = test::makeTempDir("y4m") + "/pipe";
    ASSERT_EQ(mkfifo(path.c_str(), 0600), 0);
    std::thread feeder([&] { test::writeFile(path, stream); });
    Y4mReader reader;
    Status s = reader.open(path.c_str());
    ASSERT_TRUE(s.isOk()) << s.message();
    EXPECT_EQ(reader.frameCount(), -1);
    EXPECT_EQ(reader.seekFrame(0).code(), -ESPIPE);
    Plane luma(40, 20);
    for (int f = 0; f < 3; ++f) {
        ASSERT_TRUE(reader.readFrame(luma.view()).isOk()) << f;
        EXPECT_EQ(luma.pixels[799], pattern(f, 0, 799));
    }
    EXPECT_TRUE(isEndOfStream(reader.readFrame(luma.view())));
    reader.close();
    feeder.join();
}

TEST(Y4mReader, ChecksTheDestination)
{
    const std::string stream = makeStream("YUV4MPEG2 W4 H2 Cmono\n", 1, 8);
    Y4mReader reader;
    ASSERT_TRUE(openString(reader, stream).isOk());
    Plane wrong(4, 3);
    Status s = reader.readFrame(wrong.view());
    EXPECT_EQ(s.code(), -EINVAL);
    EXPECT_STREQ(s.message(), "t.y4m: frame 0: destination is 4 x 3 (stride 4), the video 4 x 2");
    // Into a buffer, which takes the video's size; and into a strided view.
    static ImageBuffer<std::uint8_t, kMaxImagePixels> buffer;
    ASSERT_TRUE(reader.readFrame(buffer).isOk());
    EXPECT_EQ(buffer.width(), 4);
    EXPECT_EQ(buffer.at(3, 1), pattern(0, 0, 7));
    ASSERT_TRUE(reader.seekFrame(0).isOk());
    std::vector<std::uint8_t> padded(6 * 2, 0);
    ASSERT_TRUE(reader.readFrame(ImageView<std::uint8_t>(padded.data(), 4, 2, 6)).isOk());
    EXPECT_EQ(padded[6 + 3], pattern(0, 0, 7));
    EXPECT_EQ(padded[4], 0);

    Y4mReader closed;
    EXPECT_EQ(closed.readFrame(wrong.view()).code(), -EBADF);
    Status missing = closed.open("/no/such/clip.y4m");
    EXPECT_EQ(missing.code(), -ENOENT);
    EXPECT_NE(std::strstr(missing.message(), "/no/such/clip.y4m: cannot open"), nullptr);
}

TEST(RgbToYuv, Bt601FullRangeKnownValues)
{
    const struct {
        Rgb8 rgb;
        int y, u, v;
    } cases[] = {
        {{255, 255, 255}, 255, 128, 128}, {{0, 0, 0}, 0, 128, 128},   {{255, 0, 0}, 76, 85, 255},
        {{0, 255, 0}, 150, 44, 21},      {{0, 0, 255}, 29, 255, 107}, {{128, 128, 128}, 128, 128, 128},
    };
    for (const auto &c : cases) {
        std::uint8_t y = 0, u = 0, v = 0;
        rgbToYuv(c.rgb, y, u, v);
        EXPECT_EQ(y, c.y);
        EXPECT_EQ(u, c.u);
        EXPECT_EQ(v, c.v);
    }
}

TEST(RgbToYuv, SubsampledChromaIsTheBlockMean)
{
    // 3 × 3: the 420 chroma plane is 2 × 2; its last row and column cover
    // only the image's last row/column.
    std::vector<Rgb8> rgb(9, Rgb8{0, 0, 0});
    rgb[0] = {0, 0, 255};  // blue at (0, 0); block (0, 0) is one quarter blue
    rgb[8] = {255, 0, 0};  // red at (2, 2), alone in block (1, 1)
    Plane y(3, 3), u(2, 2), v(2, 2);
    ASSERT_TRUE(rgbToYuv(ImageView<const Rgb8>(rgb.data(), 3, 3), Y4mColour::Yuv420, y.view(), u.view(), v.view()).isOk());
    EXPECT_EQ(y.pixels[0], 29);
    EXPECT_EQ(y.pixels[8], 76);
    EXPECT_EQ(u.pixels[0], 160);  // 128 + 0.5·255/4 = 159.9
    EXPECT_EQ(v.pixels[0], 123);  // 128 − 0.081312·255/4 = 122.8
    EXPECT_EQ(u.pixels[1], 128);
    EXPECT_EQ(u.pixels[3], 85);
    EXPECT_EQ(v.pixels[3], 255);
    Plane wrong(3, 3);
    EXPECT_EQ(rgbToYuv(ImageView<const Rgb8>(rgb.data(), 3, 3), Y4mColour::Yuv420, y.view(), wrong.view(), v.view()).code(),
              -EINVAL);
}

TEST(Y4mReader, DamagedStreamsFailCleanly)
{
    // Random byte damage anywhere: every read either succeeds, ends the
    // stream, or fails with a message; it never crashes or loops.
    const std::string valid = makeStream("YUV4MPEG2 W6 H4 F25:1 Ip A1:1 C420jpeg XYSCSS=420JPEG\n", 3, 24 + 2 * 6);
    std::mt19937 rng(11);
    int failures = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        std::string stream = valid;
        const int damage = 1 + static_cast<int>(rng() % 3);
        for (int d = 0; d < damage; ++d) stream[rng() % stream.size()] = static_cast<char>(rng());
        if (rng() % 4 == 0) stream.resize(rng() % stream.size());
        Y4mReader reader;
        Status s = openString(reader, stream);
        if (!s) {
            EXPECT_GT(std::strlen(s.message()), 0u);
            ++failures;
            continue;
        }
        static ImageBuffer<std::uint8_t, kMaxImagePixels> luma;
        for (int f = 0; f < 5 && s.isOk(); ++f) s = reader.readFrame(luma);
        EXPECT_FALSE(s.isOk());
        EXPECT_GT(std::strlen(s.message()), 0u);
        if (!isEndOfStream(s)) ++failures;
    }
    EXPECT_GT(failures, 100);
}
