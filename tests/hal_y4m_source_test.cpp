// Y4mSource: recorded frames delivered through the FrameSource contract.
#include "eigentrack/hal/y4m_source.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <time.h>

#include "test_data.hpp"

using namespace eigentrack;
using namespace eigentrack::hal;

namespace {

constexpr int kWidth = 8, kHeight = 4;

// Frame f is filled with the value 10·f + 1; rate fpsNum:1.
std::string writeClip(const std::string &tag, int frames, int fpsNum = 30)
{
    const std::string path = test::makeTempDir(tag) + "/clip.y4m";
    std::string text = "YUV4MPEG2 W8 H4 F" + std::to_string(fpsNum) + ":1 Ip Cmono\n";
    for (int f = 0; f < frames; ++f) text += "FRAME\n" + std::string(kWidth * kHeight, static_cast<char>(10 * f + 1));
    return test::writeFile(path, text);
}

Y4mSourceOptions unpaced(bool loop = false)
{
    Y4mSourceOptions options;
    options.paced = false;
    options.loop = loop;
    return options;
}

TEST(HalY4mSource, UnpacedDeliversEveryFrameInOrderThenEndOfStream)
{
    const std::string path = writeClip("y4msrc-all", 3);
    Y4mSource source(path.c_str(), unpaced());
    ASSERT_TRUE(source.open(SourceSettings())) << "open";
    EXPECT_EQ(source.width(), kWidth);
    EXPECT_EQ(source.height(), kHeight);
    EXPECT_DOUBLE_EQ(source.frameRate(), 30.0);
    ASSERT_TRUE(source.start());
    for (int f = 0; f < 3; ++f) {
        Expected<Frame> frame = source.waitFrame(100);
        ASSERT_TRUE(frame.isOk()) << frame.status().message();
        EXPECT_EQ(frame->sequence, static_cast<std::uint32_t>(f));
        EXPECT_EQ(frame->width, kWidth);
        EXPECT_EQ(frame->stride, kWidth);
        EXPECT_EQ(frame->luma[0], 10 * f + 1);
        EXPECT_EQ(frame->luma[kWidth * kHeight - 1], 10 * f + 1);
        EXPECT_TRUE(source.release(*frame));
    }
    Expected<Frame> end = source.waitFrame(100);
    ASSERT_FALSE(end.isOk());
    EXPECT_TRUE(isEndOfStream(end.status())) << end.status().message();
    EXPECT_EQ(source.stats().frames, 3);
    EXPECT_EQ(source.stats().dropped, 0);
}

TEST(HalY4mSource, UnpacedHasNoNewFrameWhileOneIsHeld)
{
    const std::string path = writeClip("y4msrc-held", 3);
    Y4mSource source(path.c_str(), unpaced());
    ASSERT_TRUE(source.open(SourceSettings()));
    ASSERT_TRUE(source.start());
    Expected<Frame> first = source.waitFrame(0);
    ASSERT_TRUE(first.isOk());
    Expected<Frame> second = source.waitFrame(0);
    EXPECT_TRUE(isTimeout(second.status())) << second.status().message();
    // So the newest-frame helper never skips a recorded frame.
    long long skipped = 0;
    ASSERT_TRUE(source.release(*first));
    Expected<Frame> newest = waitNewestFrame(source, 0, skipped);
    ASSERT_TRUE(newest.isOk());
    EXPECT_EQ(newest->sequence, 1u);
    EXPECT_EQ(skipped, 0);
}

TEST(HalY4mSource, LoopingStartsAgainAndTheSequenceGoesOn)
{
    const std::string path = writeClip("y4msrc-loop", 2);
    Y4mSource source(path.c_str(), unpaced(true));
    ASSERT_TRUE(source.open(SourceSettings()));
    ASSERT_TRUE(source.start());
    const int expectedValue[] = {1, 11, 1, 11, 1};
    for (int i = 0; i < 5; ++i) {
        Expected<Frame> frame = source.waitFrame(0);
        ASSERT_TRUE(frame.isOk()) << frame.status().message();
        EXPECT_EQ(frame->sequence, static_cast<std::uint32_t>(i));
        EXPECT_EQ(frame->luma[0], expectedValue[i]);
        ASSERT_TRUE(source.release(*frame));
    }
}

TEST(HalY4mSource, TruncatedFileIsAnErrorNamingTheFrame)
{
    const std::string dir = test::makeTempDir("y4msrc-trunc");
    std::string text = "YUV4MPEG2 W8 H4 F30:1 Cmono\n";
    text += "FRAME\n" + std::string(32, 'a') + "FRAME\n" + std::string(20, 'b');
    const std::string path = test::writeFile(dir + "/cut.y4m", text);
    Y4mSource source(path.c_str(), unpaced());
    ASSERT_TRUE(source.open(SourceSettings()));
    ASSERT_TRUE(source.start());
    Expected<Frame> first = source.waitFrame(0);
    ASSERT_TRUE(first.isOk());
    ASSERT_TRUE(source.release(*first));
    Expected<Frame> second = source.waitFrame(0);
    ASSERT_FALSE(second.isOk());
    const std::string message = second.status().message();
    EXPECT_NE(message.find("cut.y4m"), std::string::npos) << message;
    EXPECT_NE(message.find("frame 1"), std::string::npos) << message;
    EXPECT_FALSE(isEndOfStream(second.status()));
}

TEST(HalY4mSource, MalformedHeaderFailsAtOpen)
{
    const std::string dir = test::makeTempDir("y4msrc-bad");
    const std::string path = test::writeFile(dir + "/bad.y4m", "YUV4MPEG2 W8 Cmono\nFRAME\n");
    Y4mSource source(path.c_str(), unpaced());
    const Status status = source.open(SourceSettings());
    ASSERT_FALSE(status.isOk());
    EXPECT_NE(std::string(status.message()).find("bad.y4m"), std::string::npos) << status.message();
}

TEST(HalY4mSource, PacedTimestampsAreTheFramesDueTimes)
{
    const std::string path = writeClip("y4msrc-paced", 3, 20);  // 50 ms apart
    Y4mSource source(path.c_str(), Y4mSourceOptions());
    ASSERT_TRUE(source.open(SourceSettings()));
    ASSERT_TRUE(source.start());
    std::int64_t previous = 0;
    for (int f = 0; f < 3; ++f) {
        Expected<Frame> frame = source.waitFrame(1000);
        ASSERT_TRUE(frame.isOk()) << frame.status().message();
        if (f > 0) {
            EXPECT_EQ(frame->timestampNs - previous, 50000000);
        }
        previous = frame->timestampNs;
        ASSERT_TRUE(source.release(*frame));
    }
}

TEST(HalY4mSource, PacedLosesTheFramesASlowConsumerMisses)
{
    // 100 frames at 1000 fps, frame f filled with f.
    const std::string dir = test::makeTempDir("y4msrc-slow");
    std::string text = "YUV4MPEG2 W8 H4 F1000:1 Cmono\n";
    for (int f = 0; f < 100; ++f) text += "FRAME\n" + std::string(kWidth * kHeight, static_cast<char>(f));
    const std::string path = test::writeFile(dir + "/fast.y4m", text);
    Y4mSource source(path.c_str(), Y4mSourceOptions());
    ASSERT_TRUE(source.open(SourceSettings()));
    ASSERT_TRUE(source.start());
    Expected<Frame> first = source.waitFrame(1000);
    ASSERT_TRUE(first.isOk());
    EXPECT_EQ(first->sequence, 0u);
    ASSERT_TRUE(source.release(*first));
    timespec pause{0, 20 * 1000 * 1000};  // 20 frame periods
    nanosleep(&pause, nullptr);
    Expected<Frame> late = source.waitFrame(1000);
    ASSERT_TRUE(late.isOk()) << late.status().message();
    // The frame delivered is the one due now, read from its place in the file.
    EXPECT_GE(late->sequence, 20u);
    EXPECT_LT(late->sequence, 100u);
    EXPECT_EQ(late->luma[0], static_cast<std::uint8_t>(late->sequence));
    EXPECT_EQ(source.stats().dropped, static_cast<long long>(late->sequence) - 1);
}

TEST(HalY4mSource, PacedRefusesAThirdHeldFrame)
{
    // 1000 frames: a second of slack before a busy machine runs past the end.
    const std::string path = writeClip("y4msrc-busy", 1000, 1000);
    Y4mSource source(path.c_str(), Y4mSourceOptions());
    ASSERT_TRUE(source.open(SourceSettings()));
    ASSERT_TRUE(source.start());
    Expected<Frame> a = source.waitFrame(1000);
    Expected<Frame> b = source.waitFrame(1000);
    ASSERT_TRUE(a.isOk() && b.isOk());
    Expected<Frame> c = source.waitFrame(1000);
    EXPECT_EQ(c.status().code(), -EBUSY) << c.status().message();
    EXPECT_TRUE(source.release(*a));
    EXPECT_EQ(source.release(*a).code(), -EINVAL);  // not held any more
}

TEST(HalY4mSource, WaitBeforeStartIsAnError)
{
    const std::string path = writeClip("y4msrc-nostart", 1);
    Y4mSource source(path.c_str(), unpaced());
    ASSERT_TRUE(source.open(SourceSettings()));
    EXPECT_EQ(source.waitFrame(0).status().code(), -EINVAL);
}

// ---------------------------------------------------------------- faults
// A file cut or damaged anywhere: every whole frame before the damage is
// delivered, the damaged one is reported once as -EBADMSG naming the file,
// the frame and the byte, and the stream goes on after it or ends cleanly.

constexpr int kHeaderBytes = 31;     // "YUV4MPEG2 W8 H4 F30:1 Ip Cmono\n"
constexpr int kFrameBytes = 6 + 32;  // "FRAME\n" and the luma

std::string clipText(int frames)
{
    std::string text = "YUV4MPEG2 W8 H4 F30:1 Ip Cmono\n";
    for (int f = 0; f < frames; ++f) text += "FRAME\n" + std::string(kWidth * kHeight, static_cast<char>(10 * f + 1));
    return text;
}

// Reads until the end (at most `limit` waits): the sequence numbers of the
// frames delivered (each checked against the frame it claims to be) and the
// messages of the damaged ones.
struct Delivery {
    std::vector<int> sequences;
    std::vector<std::string> damaged;
    bool ended = false;
    std::string failure;
};

Delivery readAll(Y4mSource &source, int limit = 20)
{
    Delivery d;
    for (int i = 0; i < limit; ++i) {
        Expected<Frame> frame = source.waitFrame(0);
        if (frame.isOk()) {
            const int s = static_cast<int>(frame->sequence);
            d.sequences.push_back(s);
            for (int p = 0; p < kWidth * kHeight; ++p)
                if (frame->luma[p] != 10 * s + 1) {
                    d.failure = "frame " + std::to_string(s) + " holds another frame's bytes";
                    break;
                }
            if (!source.release(*frame)) d.failure = "release failed";
            continue;
        }
        if (isCorruptFrame(frame.status())) {
            d.damaged.push_back(frame.status().message());
            continue;
        }
        if (isEndOfStream(frame.status())) d.ended = true;
        else d.failure = frame.status().message();
        break;
    }
    return d;
}

TEST(HalY4mSource, ACutAtEveryByteDeliversTheWholeFramesAndNamesTheCutOne)
{
    const std::string dir = test::makeTempDir("y4msrc-cuts");
    const std::string full = clipText(4);
    ASSERT_EQ(full.size(), static_cast<std::size_t>(kHeaderBytes + 4 * kFrameBytes));
    for (std::size_t cut = 0; cut <= full.size(); ++cut) {
        SCOPED_TRACE("cut at byte " + std::to_string(cut));
        const std::string path = test::writeFile(dir + "/cut.y4m", full.substr(0, cut));
        Y4mSource source(path.c_str(), unpaced());
        const Status opened = source.open(SourceSettings());
        if (cut < static_cast<std::size_t>(kHeaderBytes)) {
            ASSERT_FALSE(opened.isOk());
            EXPECT_EQ(std::string(opened.message()).rfind(path + ": ", 0), 0u) << opened.message();
            continue;
        }
        ASSERT_TRUE(opened) << opened.message();
        ASSERT_TRUE(source.start());
        const int whole = static_cast<int>(cut - kHeaderBytes) / kFrameBytes;
        const int rest = static_cast<int>(cut - kHeaderBytes) % kFrameBytes;
        const Delivery d = readAll(source);
        ASSERT_EQ(d.failure, "");
        ASSERT_TRUE(d.ended);
        ASSERT_EQ(static_cast<int>(d.sequences.size()), whole);
        for (int f = 0; f < whole; ++f) EXPECT_EQ(d.sequences[f], f);
        if (rest == 0) {
            EXPECT_TRUE(d.damaged.empty());
            EXPECT_EQ(source.stats().errorFrames, 0);
            continue;
        }
        ASSERT_EQ(d.damaged.size(), 1u);
        const std::string where = path + ": frame " + std::to_string(whole);
        if (rest < 6)
            EXPECT_EQ(d.damaged[0], where + " header truncated at byte " + std::to_string(cut));
        else
            EXPECT_EQ(d.damaged[0], where + " truncated at byte " + std::to_string(cut) +
                                        " (expected 32 bytes of frame data)");
        EXPECT_EQ(source.stats().errorFrames, 1);
    }
}

TEST(HalY4mSource, ADamagedFrameMarkerSkipsThatFrameOnlyForEveryByteAndValue)
{
    const std::string dir = test::makeTempDir("y4msrc-flips");
    const std::string full = clipText(4);
    const int frame1 = kHeaderBytes + kFrameBytes;
    // Every byte of frame 1's "FRAME\n", changed to each of these. A '\n'
    // turned into ' ' is left out: the header then runs on into the
    // picture and no byte says where it was meant to end (see the report
    // in docs/hal.md#y4msource: the core reader's header-length check).
    const unsigned char values[] = {0x00, 0x01, 0x0a, 0x20, 0x46, 0x7f, 0x80, 0xff};
    int cases = 0;
    for (int at = 0; at < 6; ++at)
        for (unsigned char value : values) {
            if (static_cast<unsigned char>(full[frame1 + at]) == value || (at == 5 && value == ' ')) continue;
            SCOPED_TRACE("byte " + std::to_string(at) + " of frame 1's header set to " + std::to_string(value));
            std::string text = full;
            text[frame1 + at] = static_cast<char>(value);
            const std::string path = test::writeFile(dir + "/flip.y4m", text);
            Y4mSource source(path.c_str(), unpaced());
            ASSERT_TRUE(source.open(SourceSettings()));
            ASSERT_TRUE(source.start());
            const Delivery d = readAll(source);
            ASSERT_EQ(d.failure, "");
            EXPECT_TRUE(d.ended);
            EXPECT_EQ(d.sequences, (std::vector<int>{0, 2, 3}));
            ASSERT_EQ(d.damaged.size(), 1u);
            char expected[160];
            std::snprintf(expected, sizeof(expected),
                          ": frame 1: bad FRAME marker at byte %d (0x%02x; the frame starts at byte %d)", frame1 + at,
                          value, frame1);
            EXPECT_EQ(d.damaged[0], path + expected);
            EXPECT_EQ(source.stats().errorFrames, 1);
            ++cases;
        }
    EXPECT_EQ(cases, 6 * 8 - 3);  // less the three unchanged or left out
}

TEST(HalY4mSource, ADamagedStreamHeaderFailsAtOpenNamingTheFileOrReadsAsAnotherValidClip)
{
    const std::string dir = test::makeTempDir("y4msrc-header");
    const std::string full = clipText(3);
    const unsigned char values[] = {0x00, 0x0a, 0x20, 0x30, 0x39, 0x58, 0xff};
    int refused = 0, read = 0;
    for (int at = 0; at < kHeaderBytes; ++at)
        for (unsigned char value : values) {
            if (static_cast<unsigned char>(full[at]) == value) continue;
            SCOPED_TRACE("header byte " + std::to_string(at) + " set to " + std::to_string(value));
            std::string text = full;
            text[at] = static_cast<char>(value);
            const std::string path = test::writeFile(dir + "/header.y4m", text);
            Y4mSource source(path.c_str(), unpaced());
            const Status opened = source.open(SourceSettings());
            if (!opened.isOk()) {
                EXPECT_EQ(std::string(opened.message()).rfind(path + ": ", 0), 0u) << opened.message();
                ++refused;
                continue;
            }
            // A header that still parses (another rate, another size):
            // every wait ends in a frame, a named damaged frame or the end.
            ++read;
            ASSERT_TRUE(source.start());
            int waits = 0;
            for (; waits < 50; ++waits) {
                Expected<Frame> frame = source.waitFrame(0);
                if (frame.isOk()) {
                    EXPECT_EQ(frame->width, source.width());
                    ASSERT_TRUE(source.release(*frame));
                    continue;
                }
                if (isEndOfStream(frame.status())) break;
                ASSERT_TRUE(isCorruptFrame(frame.status())) << frame.status().message();
                EXPECT_EQ(std::string(frame.status().message()).rfind(path + ": frame ", 0), 0u)
                    << frame.status().message();
            }
            EXPECT_LT(waits, 50);
        }
    EXPECT_GT(refused, 0);
    EXPECT_GT(read, 0);
    std::printf("stream header damage: %d refused at open, %d read as another clip\n", refused, read);
}

TEST(HalY4mSource, LoopingOverACutLastFrameReportsItOncePerPass)
{
    const std::string dir = test::makeTempDir("y4msrc-loopcut");
    const std::string path = test::writeFile(dir + "/cut.y4m", clipText(3).substr(0, kHeaderBytes + 2 * kFrameBytes + 20));
    Y4mSource source(path.c_str(), unpaced(true));
    ASSERT_TRUE(source.open(SourceSettings()));
    ASSERT_TRUE(source.start());
    std::vector<std::string> got;
    for (int i = 0; i < 7; ++i) {
        Expected<Frame> frame = source.waitFrame(0);
        if (frame.isOk()) {
            got.push_back(std::to_string(frame->sequence) + ":" + std::to_string(frame->luma[0]));
            ASSERT_TRUE(source.release(*frame));
        } else {
            ASSERT_TRUE(isCorruptFrame(frame.status())) << frame.status().message();
            got.push_back("damaged");
        }
    }
    // The cut frame uses up its number, as a camera's corrupt frame would.
    EXPECT_EQ(got, (std::vector<std::string>{"0:1", "1:11", "damaged", "3:1", "4:11", "damaged", "6:1"}));
    EXPECT_EQ(source.stats().errorFrames, 2);
}

TEST(HalY4mSource, PacedPastTheEndIsTheEndOfTheStream)
{
    // 5 frames at 1000 fps: after a 20 ms pause every remaining frame is
    // due and lost; the next wait is the end, not a seek error.
    const std::string path = writeClip("y4msrc-pastend", 5, 1000);
    Y4mSource source(path.c_str(), Y4mSourceOptions());
    ASSERT_TRUE(source.open(SourceSettings()));
    ASSERT_TRUE(source.start());
    Expected<Frame> first = source.waitFrame(1000);
    ASSERT_TRUE(first.isOk());
    ASSERT_TRUE(source.release(*first));
    timespec pause{0, 20 * 1000 * 1000};
    nanosleep(&pause, nullptr);
    Expected<Frame> end = source.waitFrame(1000);
    EXPECT_TRUE(isEndOfStream(end.status())) << end.status().message();
    EXPECT_EQ(source.stats().frames, 1);
}

}  // namespace
