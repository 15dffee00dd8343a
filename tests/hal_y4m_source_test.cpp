// Y4mSource: recorded frames delivered through the FrameSource contract.
#include "eigentrack/hal/y4m_source.hpp"

#include <gtest/gtest.h>

#include <string>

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
    const std::string path = writeClip("y4msrc-busy", 3, 1000);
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

}  // namespace
