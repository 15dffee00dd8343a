// Runs inside the test VM against the kernel's vivid driver (run-vm.sh):
// V4l2Source on a real V4L2 driver. Statically linked, so the initramfs
// needs nothing else. Argument: the capture node (default /dev/video0).
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cstdio>
#include <cstring>
#include <memory>

#include "eigentrack/hal/v4l2_source.hpp"

using namespace eigentrack;
using namespace eigentrack::hal;

namespace {

const char *gDevice = "/dev/video0";

// vivid's webcam input has discrete 16:9 sizes; 320 x 180 is one.
SourceSettings settings()
{
    SourceSettings s;
    s.width = 320;
    s.height = 180;
    s.fps = 30;
    return s;
}

struct StreamCheck {
    int frames = 0;
    int gaps = 0;            // places where the sequence did not go up by one
    long long missing = 0;   // frames those gaps leave out
    int backwards = 0;       // sequence numbers that did not go up
    char anomalies[96] = {}; // the first few gaps, "previous>next" 
    int distinctFrames = 0;  // frames whose content differs from the previous one
    std::int64_t firstNs = 0, lastNs = 0;
};

// n frames, each released at once; sequence numbers must follow each other.
StreamCheck stream(V4l2Source &source, int n)
{
    StreamCheck check;
    std::uint32_t previous = 0;
    std::uint64_t previousSum = 0;
    for (int i = 0; i < n; ++i) {
        Expected<Frame> frame = source.waitFrame(3000);
        EXPECT_TRUE(frame.isOk()) << frame.status().message();
        if (!frame) return check;
        if (i > 0 && frame->sequence != previous + 1) {
            ++check.gaps;
            const std::size_t used = std::strlen(check.anomalies);
            if (used + 24 < sizeof(check.anomalies))
                std::snprintf(check.anomalies + used, sizeof(check.anomalies) - used, " %u>%u", previous,
                              frame->sequence);
            if (frame->sequence > previous) check.missing += frame->sequence - previous - 1;
            else ++check.backwards;
        }
        previous = frame->sequence;
        std::uint64_t sum = 0;
        for (int y = 0; y < frame->height; ++y)
            for (int x = 0; x < frame->width; ++x) sum += frame->luma[y * frame->stride + x] * (1u + (x & 7));
        if (i > 0 && sum != previousSum) ++check.distinctFrames;
        previousSum = sum;
        if (i == 0) check.firstNs = frame->timestampNs;
        EXPECT_GE(frame->timestampNs, check.lastNs);
        check.lastNs = frame->timestampNs;
        ++check.frames;
        EXPECT_TRUE(source.release(*frame));
    }
    return check;
}

void report(const char *what, const V4l2Source &source, const StreamCheck &check)
{
    const double seconds = (check.lastNs - check.firstNs) * 1e-9;
    char fourcc[5] = {};
    const std::uint32_t pixelFormat = source.pixelFormat();
    std::memcpy(fourcc, &pixelFormat, 4);
    std::printf("VM: %s: %s %dx%d %s, %d buffers, %.1f fps asked 30; %d frames in %.2f s (%.1f fps), %d gaps, "
                "%lld dropped, %lld error frames, %lld timeouts, %lld EAGAIN%s%s\n",
                what, source.name(), source.width(), source.height(), fourcc, source.bufferCount(), source.frameRate(),
                check.frames, seconds, check.frames > 1 ? (check.frames - 1) / seconds : 0.0, check.gaps,
                source.stats().dropped, source.stats().errorFrames, source.stats().timeouts,
                source.stats().wouldBlock, check.gaps ? "; gaps:" : "", check.anomalies);
}

TEST(Vivid, NegotiatesAnInPlaceFormatAndTheRate)
{
    auto source = std::make_unique<V4l2Source>(gDevice);
    const Status opened = source->open(settings());
    ASSERT_TRUE(opened) << opened.message();
    EXPECT_TRUE(source->inPlace());
    EXPECT_EQ(source->pixelFormat(), static_cast<std::uint32_t>(V4L2_PIX_FMT_GREY));  // vivid offers it
    EXPECT_EQ(source->width(), 320);
    EXPECT_EQ(source->height(), 180);
    EXPECT_GE(source->bufferCount(), V4l2Source::kMinBuffers);
    EXPECT_NEAR(source->frameRate(), 30.0, 0.01);
}

TEST(Vivid, Streams100FramesWithContinuousSequenceNumbersThenRestarts)
{
    auto source = std::make_unique<V4l2Source>(gDevice);
    ASSERT_TRUE(source->open(settings()));
    ASSERT_TRUE(source->start());
    const long long droppedBefore = source->stats().dropped;
    const StreamCheck first = stream(*source, 100);
    report("stream", *source, first);
    EXPECT_EQ(first.frames, 100);
    // On an idle host vivid drops nothing. Under a loaded emulator its
    // thread runs late or early: it may drop a frame (a forward gap, which
    // must be counted as dropped) or, seen here about once in five runs,
    // give two buffers the same number (not a drop). A few of either are
    // the emulator's; more would be ours.
    EXPECT_LE(first.backwards, 2);
    EXPECT_EQ(source->stats().dropped - droppedBefore, first.missing);
    EXPECT_LE(first.missing, 5);
    EXPECT_EQ(source->stats().errorFrames, 0);
    EXPECT_GT(first.distinctFrames, 50);  // vivid's moving test pattern
    // 100 frames at 30 fps, plus what was dropped, span (99 + dropped) / 30 s of capture time.
    EXPECT_NEAR((first.lastNs - first.firstNs) * 1e-9, (99 + first.missing) / 30.0, 0.2);

    ASSERT_TRUE(source->stop());
    EXPECT_EQ(source->waitFrame(0).status().code(), -EINVAL);
    ASSERT_TRUE(source->start());
    const StreamCheck second = stream(*source, 30);
    report("restart", *source, second);
    EXPECT_EQ(second.frames, 30);
    EXPECT_LE(second.backwards, 2);
    EXPECT_LE(second.missing, 3);
    EXPECT_GT(second.firstNs, first.lastNs);
}

TEST(Vivid, TheNewestFrameSkipsTheOlderOnes)
{
    auto source = std::make_unique<V4l2Source>(gDevice);
    ASSERT_TRUE(source->open(settings()));
    ASSERT_TRUE(source->start());
    Expected<Frame> first = source->waitFrame(3000);
    ASSERT_TRUE(first.isOk());
    ASSERT_TRUE(source->release(*first));
    // Let about three frames pile up in the driver's queue.
    timespec pause{0, 110 * 1000 * 1000};
    nanosleep(&pause, nullptr);
    long long skipped = 0;
    Expected<Frame> newest = waitNewestFrame(*source, 3000, skipped);
    ASSERT_TRUE(newest.isOk()) << newest.status().message();
    const long long dropped = source->stats().dropped;
    std::printf("VM: newest: sequence %u after %u, %lld skipped, %lld dropped by the driver\n", newest->sequence,
                first->sequence, skipped, dropped);
    EXPECT_GE(skipped, 2);
    // Every frame in between was skipped by us or dropped by vivid; a
    // number vivid repeats (see above) makes the newest one lower.
    EXPECT_GT(newest->sequence, first->sequence + 1);
    EXPECT_LE(newest->sequence, first->sequence + 1 + skipped + dropped);
    EXPECT_GE(newest->sequence + 2, first->sequence + 1 + skipped + dropped);
    ASSERT_TRUE(source->release(*newest));
}

// The real driver behind a filter that hides every format but YUYV, so
// that the packed fallback runs against it too.
struct YuyvOnly {
    static int ioctl(void *, int fd, unsigned long request, void *arg)
    {
        if (request != VIDIOC_ENUM_FMT) return systemDeviceOps().ioctl(nullptr, fd, request, arg);
        auto *desc = static_cast<v4l2_fmtdesc *>(arg);
        const std::uint32_t wanted = desc->index;
        std::uint32_t seen = 0;
        for (std::uint32_t i = 0;; ++i) {
            desc->index = i;
            if (systemDeviceOps().ioctl(nullptr, fd, request, arg) < 0) return -1;
            if (desc->pixelformat == V4L2_PIX_FMT_YUYV && seen++ == wanted) {
                desc->index = wanted;
                return 0;
            }
        }
    }
};

TEST(Vivid, YuyvFallbackStreamsExtractedLuma)
{
    DeviceOps ops = systemDeviceOps();
    ops.ioctl = YuyvOnly::ioctl;
    auto source = std::make_unique<V4l2Source>(gDevice, ops);
    ASSERT_TRUE(source->open(settings()));
    EXPECT_EQ(source->pixelFormat(), static_cast<std::uint32_t>(V4L2_PIX_FMT_YUYV));
    EXPECT_FALSE(source->inPlace());
    ASSERT_TRUE(source->start());
    const StreamCheck check = stream(*source, 30);
    report("yuyv", *source, check);
    EXPECT_EQ(check.frames, 30);
    EXPECT_LE(check.backwards, 2);
    EXPECT_LE(check.missing, 3);
    EXPECT_GT(check.distinctFrames, 15);
}

}  // namespace

int main(int argc, char **argv)
{
    ::testing::InitGoogleTest(&argc, argv);
    if (argc > 1) gDevice = argv[1];
    return RUN_ALL_TESTS();
}
