// V4l2Source against a fake device behind the DeviceOps seam: format
// negotiation, buffers, streaming, and the faults the kernel's drivers do
// not produce on demand (EAGAIN, EINTR, EIO, ENODEV mid-stream, a buffer
// flagged as corrupt, a gap in the sequence numbers, a short buffer).
#include "eigentrack/hal/v4l2_source.hpp"

#include "hal_fake_device.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

using namespace eigentrack;
using namespace eigentrack::hal;
using eigentrack::test::Event;
using eigentrack::test::FakeDevice;

namespace {

SourceSettings settings(int w = 16, int h = 8, double fps = 30)
{
    SourceSettings s;
    s.width = w;
    s.height = h;
    s.fps = fps;
    return s;
}

void expectLuma(const Frame &frame, std::uint32_t sequence)
{
    for (int y = 0; y < frame.height; ++y)
        for (int x = 0; x < frame.width; ++x)
            ASSERT_EQ(frame.luma[y * frame.stride + x], FakeDevice::luma(sequence, x, y)) << x << "," << y;
}

class HalV4l2Source : public ::testing::Test {
protected:
    FakeDevice device;
    DeviceOps ops;
    // Large (two luma copies): not on the stack.
    std::unique_ptr<V4l2Source> source;

    void SetUp() override { ops = device.ops(); }
    void openAndStart()
    {
        source = std::make_unique<V4l2Source>("/dev/video7", ops);
        const Status opened = source->open(settings());
        ASSERT_TRUE(opened) << opened.message();
        const Status started = source->start();
        ASSERT_TRUE(started) << started.message();
    }
    Status openOnly()
    {
        source = std::make_unique<V4l2Source>("/dev/video7", ops);
        return source->open(settings());
    }
};

TEST_F(HalV4l2Source, PrefersAFormatWhoseLumaIsUsedInPlace)
{
    device.formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_GREY};
    device.padding = 16;
    openAndStart();
    EXPECT_EQ(source->pixelFormat(), static_cast<std::uint32_t>(V4L2_PIX_FMT_GREY));
    EXPECT_TRUE(source->inPlace());
    EXPECT_EQ(source->bufferCount(), 4);
    EXPECT_STREQ(source->name(), "/dev/video7 (fake camera)");
    device.script = {Event::Frame};
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk()) << frame.status().message();
    EXPECT_EQ(frame->stride, 16 + 16);
    EXPECT_EQ(frame->luma, device.memory[0].data());  // no copy
    expectLuma(*frame, 0);
    EXPECT_EQ(frame->timestampNs, 100000000000LL);
}

TEST_F(HalV4l2Source, Nv12BeatsYuyv)
{
    device.formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_NV12};
    openAndStart();
    EXPECT_EQ(source->pixelFormat(), static_cast<std::uint32_t>(V4L2_PIX_FMT_NV12));
}

TEST_F(HalV4l2Source, YuyvFallsBackToExtractedLuma)
{
    device.formats = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV};
    openAndStart();
    EXPECT_EQ(source->pixelFormat(), static_cast<std::uint32_t>(V4L2_PIX_FMT_YUYV));
    EXPECT_FALSE(source->inPlace());
    device.script = {Event::Frame, Event::Frame};
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk()) << frame.status().message();
    EXPECT_EQ(frame->stride, 16);
    expectLuma(*frame, 0);
    // The device's buffer went back at once; the copy is held.
    EXPECT_EQ(device.queued.size(), 4u);
    Expected<Frame> second = source->waitFrame(100);
    ASSERT_TRUE(second.isOk());
    expectLuma(*second, 1);
    expectLuma(*frame, 0);  // the first copy is untouched
    EXPECT_EQ(source->waitFrame(100).status().code(), -EBUSY);
    EXPECT_TRUE(source->release(*frame));
    EXPECT_TRUE(source->release(*second));
}

TEST_F(HalV4l2Source, ACopiedFrameWhoseBufferCannotGoBackFreesItsCopy)
{
    device.formats = {V4L2_PIX_FMT_YUYV};
    openAndStart();
    device.script = {Event::Frame, Event::Frame, Event::Frame};
    device.failNextQbuf = EIO;
    Expected<Frame> failed = source->waitFrame(100);
    EXPECT_EQ(failed.status().code(), -EIO);
    EXPECT_NE(std::string(failed.status().message()).find("VIDIOC_QBUF"), std::string::npos)
        << failed.status().message();
    // Both copies are free again: two frames can be held at once.
    Expected<Frame> first = source->waitFrame(100);
    ASSERT_TRUE(first.isOk()) << first.status().message();
    Expected<Frame> second = source->waitFrame(100);
    ASSERT_TRUE(second.isOk()) << second.status().message();
    expectLuma(*second, 2);
    EXPECT_TRUE(source->release(*first));
    EXPECT_TRUE(source->release(*second));
}

TEST_F(HalV4l2Source, UyvyLumaIsTheOddBytes)
{
    device.formats = {V4L2_PIX_FMT_UYVY};
    openAndStart();
    device.script = {Event::Frame};
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk());
    expectLuma(*frame, 0);
}

TEST_F(HalV4l2Source, NoUsableFormatIsRefusedNamingTheIoctl)
{
    device.formats = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_RGB565};
    const Status status = openOnly();
    EXPECT_EQ(status.code(), -ENOTSUP);
    EXPECT_STREQ(status.message(), "/dev/video7 (fake camera): VIDIOC_ENUM_FMT: none of GREY, NV12, NV21, YUV420, "
                                   "YVU420, YUYV, UYVY is offered");
    EXPECT_EQ(device.closes, 1);
}

TEST_F(HalV4l2Source, FewerThanThreeBuffersAreRefused)
{
    device.grantBuffers = 2;
    const Status status = openOnly();
    EXPECT_EQ(status.code(), -ENOMEM);
    EXPECT_STREQ(status.message(), "/dev/video7 (fake camera): VIDIOC_REQBUFS: granted 2 buffers, need 3..4");
}

TEST_F(HalV4l2Source, AFrameBeyondTheCapacityIsRefusedNamingIt)
{
    device.width = 1280;
    device.height = 720;
    const Status status = openOnly();
    EXPECT_EQ(status.code(), -ERANGE);
    EXPECT_NE(std::string(status.message()).find("1280 x 720, beyond kMaxImageWidth x kMaxImageHeight = 640 x 480"),
              std::string::npos)
        << status.message();
}

TEST_F(HalV4l2Source, AsksForTheRateWithSParm)
{
    openAndStart();
    EXPECT_EQ(device.timeperframe.numerator, 1000u);
    EXPECT_EQ(device.timeperframe.denominator, 30000u);
    EXPECT_DOUBLE_EQ(source->frameRate(), 30.0);
}

TEST_F(HalV4l2Source, WithoutRateControlTheDriversRateIsReported)
{
    device.rateControl = false;
    openAndStart();
    EXPECT_DOUBLE_EQ(source->frameRate(), 25.0);
}

TEST_F(HalV4l2Source, StreamsWithContinuousSequenceNumbers)
{
    openAndStart();
    device.script.assign(10, Event::Frame);
    for (std::uint32_t i = 0; i < 10; ++i) {
        Expected<Frame> frame = source->waitFrame(100);
        ASSERT_TRUE(frame.isOk()) << frame.status().message();
        EXPECT_EQ(frame->sequence, i);
        ASSERT_TRUE(source->release(*frame));
    }
    EXPECT_EQ(source->stats().frames, 10);
    EXPECT_EQ(source->stats().dropped, 0);
}

TEST_F(HalV4l2Source, ASequenceGapCountsAsDrops)
{
    openAndStart();
    device.script = {Event::Frame, Event::Gap, Event::Frame};
    std::uint32_t sequences[3];
    for (auto &s : sequences) {
        Expected<Frame> frame = source->waitFrame(100);
        ASSERT_TRUE(frame.isOk());
        s = frame->sequence;
        ASSERT_TRUE(source->release(*frame));
    }
    EXPECT_EQ(sequences[0], 0u);
    EXPECT_EQ(sequences[1], 4u);
    EXPECT_EQ(sequences[2], 5u);
    EXPECT_EQ(source->stats().dropped, 3);
}

TEST_F(HalV4l2Source, ARepeatedOrOlderSequenceNumberIsNoDrop)
{
    openAndStart();
    device.script = {Event::Frame, Event::Frame, Event::Frame};
    Expected<Frame> a = source->waitFrame(100);
    ASSERT_TRUE(a.isOk());
    ASSERT_TRUE(source->release(*a));
    device.sequence = 0;  // the driver repeats 0
    Expected<Frame> b = source->waitFrame(100);
    ASSERT_TRUE(b.isOk());
    EXPECT_EQ(b->sequence, 0u);
    ASSERT_TRUE(source->release(*b));
    Expected<Frame> c = source->waitFrame(100);
    ASSERT_TRUE(c.isOk());
    EXPECT_EQ(c->sequence, 1u);
    EXPECT_EQ(source->stats().dropped, 0);
}

TEST_F(HalV4l2Source, AnErrorFlaggedBufferIsReportedCountedAndRequeued)
{
    device.formats = {V4L2_PIX_FMT_GREY};
    openAndStart();
    device.script = {Event::ErrorFrame, Event::Frame};
    Expected<Frame> corrupt = source->waitFrame(100);
    EXPECT_TRUE(isCorruptFrame(corrupt.status())) << corrupt.status().message();
    EXPECT_STREQ(corrupt.status().message(), "/dev/video7 (fake camera): VIDIOC_DQBUF: frame 0 (buffer 0) is flagged "
                                             "as corrupt (V4L2_BUF_FLAG_ERROR): skipped");
    EXPECT_EQ(device.queued.size(), 4u);  // back at once
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk());
    EXPECT_EQ(frame->sequence, 1u);
    EXPECT_EQ(source->stats().errorFrames, 1);
    EXPECT_EQ(source->stats().dropped, 0);
    EXPECT_EQ(device.queued.size(), 3u);  // the corrupt one went back, the good one is held
}

TEST_F(HalV4l2Source, AShortBufferIsRejectedNamingTheSizes)
{
    openAndStart();
    device.script = {Event::ShortFrame, Event::Frame};
    Expected<Frame> corrupt = source->waitFrame(100);
    EXPECT_TRUE(isCorruptFrame(corrupt.status()));
    EXPECT_STREQ(corrupt.status().message(), "/dev/video7 (fake camera): VIDIOC_DQBUF: frame 0 (buffer 0) holds 128 "
                                             "bytes, a 16 x 8 YUYV frame needs 256: skipped");
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk());
    EXPECT_EQ(frame->sequence, 1u);
    EXPECT_EQ(source->stats().errorFrames, 1);
    EXPECT_EQ(source->stats().frames, 1);
}

TEST_F(HalV4l2Source, ACorruptFrameMetWhileSkippingIsHandedOver)
{
    device.formats = {V4L2_PIX_FMT_GREY};
    openAndStart();
    device.script = {Event::Frame, Event::ShortFrame, Event::Frame};
    long long skipped = 0;
    Status corrupt;
    Expected<Frame> newest = waitNewestFrame(*source, 100, skipped, &corrupt);
    ASSERT_TRUE(newest.isOk());
    EXPECT_EQ(newest->sequence, 0u);  // the search ends at the corrupt one
    EXPECT_EQ(skipped, 0);
    EXPECT_TRUE(isCorruptFrame(corrupt)) << corrupt.message();
    EXPECT_STREQ(corrupt.message(), "/dev/video7 (fake camera): VIDIOC_DQBUF: frame 1 (buffer 1) holds 64 bytes, a "
                                    "16 x 8 GREY frame needs 128: skipped");
    ASSERT_TRUE(source->release(*newest));
    Expected<Frame> next = waitNewestFrame(*source, 100, skipped, &corrupt);
    ASSERT_TRUE(next.isOk());
    EXPECT_EQ(next->sequence, 2u);
}

TEST_F(HalV4l2Source, DuplicateAndBackwardsFramesPassThroughWithoutCountingDrops)
{
    // The source delivers what the device gives; judging the order is the
    // consumer's (FrameOrderCheck, tests/hal_frame_order_test.cpp).
    openAndStart();
    device.script = {Event::Frame, Event::Frame, Event::Duplicate, Event::Backwards, Event::Frame};
    const std::uint32_t expectedSequence[] = {0, 1, 1, 0, 2};
    const std::int64_t expectedNs[] = {100000000000LL, 100001000000LL, 100001000000LL, 99967667000LL, 100002000000LL};
    for (int i = 0; i < 5; ++i) {
        Expected<Frame> frame = source->waitFrame(100);
        ASSERT_TRUE(frame.isOk()) << i;
        EXPECT_EQ(frame->sequence, expectedSequence[i]) << i;
        EXPECT_EQ(frame->timestampNs, expectedNs[i]) << i;
        ASSERT_TRUE(source->release(*frame));
    }
    EXPECT_EQ(source->stats().dropped, 0);
    EXPECT_EQ(source->stats().frames, 5);
}

TEST_F(HalV4l2Source, EagainAndEintrAreRetriedAndCounted)
{
    openAndStart();
    device.script = {Event::PollEintr, Event::Eagain, Event::Eintr, Event::Frame};
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk()) << frame.status().message();
    EXPECT_EQ(frame->sequence, 0u);
    EXPECT_EQ(source->stats().wouldBlock, 1);
    EXPECT_EQ(source->stats().interrupted, 2);
}

TEST_F(HalV4l2Source, ATimeoutIsReportedAndCounted)
{
    openAndStart();
    device.script = {Event::PollTimeout, Event::Frame};
    Expected<Frame> none = source->waitFrame(50);
    EXPECT_TRUE(isTimeout(none.status())) << none.status().message();
    EXPECT_STREQ(none.status().message(), "/dev/video7 (fake camera): no frame within 50 ms");
    EXPECT_EQ(source->stats().timeouts, 1);
    EXPECT_TRUE(source->waitFrame(50).isOk());
    // A zero timeout polls: no frame is no timeout.
    EXPECT_TRUE(isTimeout(source->waitFrame(0).status()));
    EXPECT_EQ(source->stats().timeouts, 1);
}

TEST_F(HalV4l2Source, EioMidStreamIsAnErrorNamingDeviceAndIoctl)
{
    openAndStart();
    device.script = {Event::Frame, Event::Eio, Event::Frame};
    Expected<Frame> first = source->waitFrame(100);
    ASSERT_TRUE(first.isOk());
    ASSERT_TRUE(source->release(*first));
    Expected<Frame> failed = source->waitFrame(100);
    EXPECT_EQ(failed.status().code(), -EIO);
    EXPECT_STREQ(failed.status().message(), "/dev/video7 (fake camera): VIDIOC_DQBUF failed: Input/output error");
    EXPECT_FALSE(isDeviceGone(failed.status()));
    // Transient: the stream goes on.
    Expected<Frame> next = source->waitFrame(100);
    ASSERT_TRUE(next.isOk());
    EXPECT_EQ(next->sequence, 1u);
}

TEST_F(HalV4l2Source, EnodevMidStreamSaysTheDeviceHasGoneAndReopeningWorks)
{
    openAndStart();
    device.script = {Event::Frame, Event::Enodev};
    Expected<Frame> first = source->waitFrame(100);
    ASSERT_TRUE(first.isOk());
    ASSERT_TRUE(source->release(*first));
    Expected<Frame> gone = source->waitFrame(100);
    EXPECT_TRUE(isDeviceGone(gone.status()));
    EXPECT_STREQ(gone.status().message(), "/dev/video7 (fake camera): VIDIOC_DQBUF: device has gone (unplugged?)");
    source->close();
    EXPECT_EQ(device.mapped, 0);
    EXPECT_EQ(device.closes, 1);
    // Still unplugged: opening fails with the device's error.
    EXPECT_EQ(source->open(settings()).code(), -ENOENT);
    // Plugged in again.
    device.gone = false;
    device.script = {Event::Frame};
    device.sequence = 0;
    const Status reopened = source->open(settings());
    ASSERT_TRUE(reopened) << reopened.message();
    ASSERT_TRUE(source->start());
    Expected<Frame> again = source->waitFrame(100);
    ASSERT_TRUE(again.isOk()) << again.status().message();
    EXPECT_EQ(again->sequence, 0u);
    EXPECT_EQ(source->stats().dropped, 0);  // a new stream, not a gap
}

TEST_F(HalV4l2Source, StopAndRestartRequeuesEveryBuffer)
{
    openAndStart();
    device.script = {Event::Frame, Event::Frame};
    Expected<Frame> held = source->waitFrame(100);
    ASSERT_TRUE(held.isOk());
    ASSERT_TRUE(source->stop());
    EXPECT_EQ(device.streamOffs, 1);
    EXPECT_TRUE(device.queued.empty());
    EXPECT_EQ(source->waitFrame(0).status().code(), -EINVAL);
    ASSERT_TRUE(source->start());
    EXPECT_EQ(device.streamOns, 2);
    EXPECT_EQ(device.queued.size(), 4u);
    device.sequence = 50;  // drivers may or may not restart the count
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk());
    EXPECT_EQ(frame->sequence, 50u);
    EXPECT_EQ(source->stats().dropped, 0);
}

TEST_F(HalV4l2Source, TheNewestFrameIsTakenAndTheOlderOnesCounted)
{
    device.formats = {V4L2_PIX_FMT_GREY};
    openAndStart();
    device.script = {Event::Frame, Event::Frame, Event::Frame};
    long long skipped = 0;
    Expected<Frame> newest = waitNewestFrame(*source, 100, skipped);
    ASSERT_TRUE(newest.isOk());
    EXPECT_EQ(newest->sequence, 2u);
    EXPECT_EQ(skipped, 2);
    EXPECT_EQ(device.queued.size(), 3u);
    expectLuma(*newest, 2);
}

TEST_F(HalV4l2Source, ReleasingAFrameTwiceIsRefused)
{
    openAndStart();
    device.script = {Event::Frame};
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk());
    ASSERT_TRUE(source->release(*frame));
    EXPECT_EQ(source->release(*frame).code(), -EINVAL);
}

TEST(HalV4l2SourceSystem, AMissingDeviceIsAnErrorNamingIt)
{
    auto source = std::make_unique<V4l2Source>("/dev/video-none");
    const Status status = source->open(SourceSettings());
    EXPECT_EQ(status.code(), -ENOENT);
    EXPECT_STREQ(status.message(), "/dev/video-none: open failed: No such file or directory");
}

}  // namespace
