// V4l2Source against a fake device behind the DeviceOps seam: format
// negotiation, buffers, streaming, and the faults the kernel's drivers do
// not produce on demand (EAGAIN, EINTR, EIO, ENODEV mid-stream, a buffer
// flagged as corrupt, a gap in the sequence numbers, a short buffer).
#include "eigentrack/hal/v4l2_source.hpp"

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

namespace {

// What the device does next, in order. Poll* events act on poll(), the
// others on VIDIOC_DQBUF (after a poll that reports the device readable).
enum class Event { Frame, ErrorFrame, ShortFrame, Gap, Eagain, Eintr, Eio, Enodev, PollTimeout, PollEintr };

struct FakeDevice {
    // Configuration.
    std::vector<std::uint32_t> formats{V4L2_PIX_FMT_YUYV};
    int width = 16, height = 8;
    std::uint32_t padding = 0;  // extra bytes per line
    std::uint32_t grantBuffers = 4;
    bool rateControl = true;
    std::uint32_t gapSize = 3;

    // State.
    std::deque<Event> script;
    std::vector<std::vector<std::uint8_t>> memory;
    std::deque<int> queued;
    std::uint32_t pixelformat = 0;
    std::uint32_t sequence = 0;
    bool streaming = false;
    bool gone = false;
    int opens = 0, closes = 0, streamOns = 0, streamOffs = 0, mapped = 0;
    v4l2_fract timeperframe{1, 25};

    std::uint32_t bytesPerLine() const
    {
        const int bpp = (pixelformat == V4L2_PIX_FMT_YUYV || pixelformat == V4L2_PIX_FMT_UYVY) ? 2 : 1;
        return static_cast<std::uint32_t>(width * bpp) + padding;
    }
    std::uint32_t imageBytes() const { return bytesPerLine() * static_cast<std::uint32_t>(height); }

    // Pixel value of luma sample x of row y in frame `sequence`.
    static std::uint8_t luma(std::uint32_t sequence, int x, int y)
    {
        return static_cast<std::uint8_t>(sequence * 16 + y * 4 + x);
    }

    void fill(int index)
    {
        std::vector<std::uint8_t> &m = memory[index];
        const bool packed = pixelformat == V4L2_PIX_FMT_YUYV || pixelformat == V4L2_PIX_FMT_UYVY;
        const int first = pixelformat == V4L2_PIX_FMT_UYVY ? 1 : 0;
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                std::uint8_t *row = m.data() + y * bytesPerLine();
                if (packed) {
                    row[2 * x + first] = luma(sequence, x, y);
                    row[2 * x + 1 - first] = 128;
                } else {
                    row[x] = luma(sequence, x, y);
                }
            }
    }

    int ioctl(unsigned long request, void *arg)
    {
        if (gone) return fail(ENODEV);
        switch (request) {
        case VIDIOC_QUERYCAP: {
            auto *caps = static_cast<v4l2_capability *>(arg);
            std::snprintf(reinterpret_cast<char *>(caps->card), sizeof(caps->card), "fake camera");
            caps->capabilities = V4L2_CAP_DEVICE_CAPS | V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
            caps->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
            return 0;
        }
        case VIDIOC_ENUM_FMT: {
            auto *desc = static_cast<v4l2_fmtdesc *>(arg);
            if (desc->index >= formats.size()) return fail(EINVAL);
            desc->pixelformat = formats[desc->index];
            return 0;
        }
        case VIDIOC_S_FMT: {
            auto *f = static_cast<v4l2_format *>(arg);
            pixelformat = f->fmt.pix.pixelformat;
            f->fmt.pix.width = static_cast<std::uint32_t>(width);
            f->fmt.pix.height = static_cast<std::uint32_t>(height);
            f->fmt.pix.field = V4L2_FIELD_NONE;
            f->fmt.pix.bytesperline = bytesPerLine();
            f->fmt.pix.sizeimage = imageBytes();
            return 0;
        }
        case VIDIOC_S_PARM:
            if (!rateControl) return fail(ENOTTY);
            timeperframe = static_cast<v4l2_streamparm *>(arg)->parm.capture.timeperframe;
            return 0;
        case VIDIOC_G_PARM:
            static_cast<v4l2_streamparm *>(arg)->parm.capture.timeperframe = timeperframe;
            return 0;
        case VIDIOC_REQBUFS: {
            auto *r = static_cast<v4l2_requestbuffers *>(arg);
            if (r->count == 0) {
                memory.clear();
                return 0;
            }
            r->count = grantBuffers;
            queued.clear();
            memory.assign(grantBuffers, std::vector<std::uint8_t>(imageBytes()));
            return 0;
        }
        case VIDIOC_QUERYBUF: {
            auto *b = static_cast<v4l2_buffer *>(arg);
            b->length = imageBytes();
            b->m.offset = b->index << 16;
            return 0;
        }
        case VIDIOC_QBUF: {
            const int index = static_cast<int>(static_cast<v4l2_buffer *>(arg)->index);
            for (int q : queued)
                if (q == index) return fail(EINVAL);
            queued.push_back(index);
            return 0;
        }
        case VIDIOC_STREAMON:
            ++streamOns;
            streaming = true;
            return 0;
        case VIDIOC_STREAMOFF:
            ++streamOffs;
            streaming = false;
            queued.clear();
            return 0;
        case VIDIOC_DQBUF:
            return dequeue(*static_cast<v4l2_buffer *>(arg));
        }
        return fail(ENOTTY);
    }

    int dequeue(v4l2_buffer &b)
    {
        if (script.empty() || queued.empty()) return fail(EAGAIN);
        const Event e = script.front();
        switch (e) {
        case Event::Eagain: script.pop_front(); return fail(EAGAIN);
        case Event::Eintr: script.pop_front(); return fail(EINTR);
        case Event::Eio: script.pop_front(); return fail(EIO);
        case Event::Enodev: gone = true; return fail(ENODEV);
        default: break;
        }
        script.pop_front();
        if (e == Event::Gap) sequence += gapSize;
        const int index = queued.front();
        queued.pop_front();
        fill(index);
        b.index = static_cast<std::uint32_t>(index);
        b.sequence = sequence++;
        b.bytesused = e == Event::ShortFrame ? imageBytes() / 2 : imageBytes();
        b.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | (e == Event::ErrorFrame ? V4L2_BUF_FLAG_ERROR : 0);
        b.timestamp.tv_sec = 100;
        b.timestamp.tv_usec = static_cast<long>(b.sequence) * 1000;
        return 0;
    }

    int poll(int)
    {
        if (gone) return 1;  // POLLERR on a real device; DQBUF says ENODEV
        if (script.empty()) return 0;
        if (script.front() == Event::PollTimeout) {
            script.pop_front();
            return 0;
        }
        if (script.front() == Event::PollEintr) {
            script.pop_front();
            return fail(EINTR);
        }
        return 1;
    }

    static int fail(int error)
    {
        errno = error;
        return -1;
    }

    DeviceOps ops()
    {
        DeviceOps o;
        o.context = this;
        o.open = [](void *c, const char *, int) {
            auto *d = static_cast<FakeDevice *>(c);
            if (d->gone) return fail(ENOENT);
            ++d->opens;
            return 42;
        };
        o.close = [](void *c, int) {
            ++static_cast<FakeDevice *>(c)->closes;
            return 0;
        };
        o.ioctl = [](void *c, int, unsigned long request, void *arg) {
            return static_cast<FakeDevice *>(c)->ioctl(request, arg);
        };
        o.poll = [](void *c, pollfd *fds, nfds_t, int timeoutMs) {
            const int r = static_cast<FakeDevice *>(c)->poll(timeoutMs);
            if (r > 0) fds[0].revents = POLLIN;
            return r;
        };
        o.mmap = [](void *c, std::size_t, int, int, int, off_t offset) -> void * {
            auto *d = static_cast<FakeDevice *>(c);
            ++d->mapped;
            return d->memory[static_cast<std::size_t>(offset >> 16)].data();
        };
        o.munmap = [](void *c, void *, std::size_t) {
            --static_cast<FakeDevice *>(c)->mapped;
            return 0;
        };
        return o;
    }
};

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

TEST_F(HalV4l2Source, AnErrorFlaggedBufferIsSkippedCountedAndRequeued)
{
    device.formats = {V4L2_PIX_FMT_GREY};
    openAndStart();
    device.script = {Event::ErrorFrame, Event::Frame};
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk());
    EXPECT_EQ(frame->sequence, 1u);
    EXPECT_EQ(source->stats().errorFrames, 1);
    EXPECT_EQ(source->stats().dropped, 0);
    EXPECT_EQ(device.queued.size(), 3u);  // the corrupt one went back, the good one is held
}

TEST_F(HalV4l2Source, AShortBufferIsSkippedAsCorrupt)
{
    openAndStart();
    device.script = {Event::ShortFrame, Event::Frame};
    Expected<Frame> frame = source->waitFrame(100);
    ASSERT_TRUE(frame.isOk());
    EXPECT_EQ(frame->sequence, 1u);
    EXPECT_EQ(source->stats().errorFrames, 1);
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
