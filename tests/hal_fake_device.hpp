#pragma once
// A fake V4L2 capture device behind hal::DeviceOps, for the tests of
// V4l2Source (tests/hal_v4l2_source_test.cpp) and of the daemon's fault
// handling (tests/fault_*_test.cpp): it plays a script of events (frames,
// corrupt and short buffers, sequence gaps, duplicates, frames out of order
// or late, EAGAIN, EINTR, EIO, ENODEV) that the kernel's drivers do not
// produce on demand. Poll says "readable" only while the script has an
// event, so a test hands the device one frame at a time.

#include <linux/videodev2.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <deque>
#include <functional>
#include <vector>

#include "eigentrack/hal/device_ops.hpp"

namespace eigentrack::test {

using hal::DeviceOps;

// What the device does next, in order. Poll* events act on poll(), the
// others on VIDIOC_DQBUF (after a poll that reports the device readable).
// Duplicate delivers the previous frame's sequence number and timestamp
// again; Backwards, an older frame (sequence and time one period back) after
// a newer one; Late, a frame captured lateUs before it is dequeued.
enum class Event {
    Frame, ErrorFrame, ShortFrame, Gap, Eagain, Eintr, Eio, Enodev, PollTimeout, PollEintr, Duplicate, Backwards, Late
};

struct FakeDevice {
    // Configuration.
    std::vector<std::uint32_t> formats{V4L2_PIX_FMT_YUYV};
    int width = 16, height = 8;
    std::uint32_t padding = 0;  // extra bytes per line
    std::uint32_t grantBuffers = 4;
    bool rateControl = true;
    std::uint32_t gapSize = 3;
    // When set, the next VIDIOC_QBUF while streaming fails with this errno (once).
    int failNextQbuf = 0;
    // Timestamps: 100 s + sequence ms, or (realTime) CLOCK_MONOTONIC at
    // dequeue, as a driver stamps them; Late frames are lateUs older.
    bool realTime = false;
    long lateUs = 400000;
    // Fills the luma of frame `sequence` (GREY only); the default pattern otherwise.
    std::function<void(std::uint32_t sequence, std::uint8_t *luma, int stride)> painter;

    // State.
    std::deque<Event> script;
    std::vector<std::vector<std::uint8_t>> memory;
    std::deque<int> queued;
    std::uint32_t pixelformat = 0;
    std::uint32_t sequence = 0;
    std::uint32_t lastSequence = 0;
    timeval lastTimestamp{};
    bool streaming = false;
    bool gone = false;
    int openAttempts = 0, opens = 0, closes = 0, streamOns = 0, streamOffs = 0, mapped = 0;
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

    void fill(int index, std::uint32_t frameSequence)
    {
        std::vector<std::uint8_t> &m = memory[index];
        if (painter && pixelformat == V4L2_PIX_FMT_GREY) {
            painter(frameSequence, m.data(), static_cast<int>(bytesPerLine()));
            return;
        }
        const std::uint32_t sequence = frameSequence;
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
            if (streaming && failNextQbuf) {
                const int e = failNextQbuf;
                failNextQbuf = 0;
                return fail(e);
            }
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
        std::uint32_t frameSequence = sequence;
        timeval stamp{100, static_cast<long>(sequence) * 1000};
        if (realTime) {
            timespec now{};
            clock_gettime(CLOCK_MONOTONIC, &now);
            stamp = {now.tv_sec, now.tv_nsec / 1000};
            if (e == Event::Late) stamp = addUs(stamp, -lateUs);
        }
        if (e == Event::Duplicate) {
            frameSequence = lastSequence;
            stamp = lastTimestamp;
        } else if (e == Event::Backwards) {
            frameSequence = lastSequence - 1;
            stamp = addUs(lastTimestamp, -33333);
        } else {
            ++sequence;
        }
        fill(index, frameSequence);
        b.index = static_cast<std::uint32_t>(index);
        b.sequence = frameSequence;
        b.bytesused = e == Event::ShortFrame ? imageBytes() / 2 : imageBytes();
        b.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | (e == Event::ErrorFrame ? V4L2_BUF_FLAG_ERROR : 0);
        b.timestamp = stamp;
        if (e != Event::Backwards) {
            lastSequence = frameSequence;
            lastTimestamp = stamp;
        }
        return 0;
    }

    static timeval addUs(timeval t, long us)
    {
        long long total = static_cast<long long>(t.tv_sec) * 1000000 + t.tv_usec + us;
        return {static_cast<time_t>(total / 1000000), static_cast<suseconds_t>(total % 1000000)};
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
            ++d->openAttempts;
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

}  // namespace eigentrack::test
