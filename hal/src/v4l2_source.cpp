#include "eigentrack/hal/v4l2_source.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cmath>
#include <cstdio>
#include <cstring>

namespace eigentrack::hal {

namespace {

struct FormatChoice {
    std::uint32_t fourcc;
    bool packed;
    PackedFormat packedFormat;
};

// In order of preference: luma plane first and usable in place, then packed.
constexpr FormatChoice kFormats[] = {
    {V4L2_PIX_FMT_GREY, false, PackedFormat::Yuyv},   {V4L2_PIX_FMT_NV12, false, PackedFormat::Yuyv},
    {V4L2_PIX_FMT_NV21, false, PackedFormat::Yuyv},   {V4L2_PIX_FMT_YUV420, false, PackedFormat::Yuyv},
    {V4L2_PIX_FMT_YVU420, false, PackedFormat::Yuyv}, {V4L2_PIX_FMT_YUYV, true, PackedFormat::Yuyv},
    {V4L2_PIX_FMT_UYVY, true, PackedFormat::Uyvy},
};

void fourccText(std::uint32_t fourcc, char text[5])
{
    for (int i = 0; i < 4; ++i) {
        const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
        text[i] = c >= 32 && c < 127 ? c : '?';
    }
    text[4] = '\0';
}

}  // namespace

Status V4l2Source::fail(int error, const char *call) const
{
    if (error == ENODEV)
        return Status::error(ENODEV, "%s: %s: device has gone (unplugged?)", name_, call);
    return Status::error(error, "%s: %s failed: %s", name_, call, std::strerror(error));
}

// ioctl with EINTR retried; returns 0, or -1 with the errno in error.
int V4l2Source::xioctl(unsigned long request, void *arg, int &error)
{
    for (;;) {
        errno = 0;
        if (ops_.ioctl(ops_.context, fd_, request, arg) == 0) return 0;
        error = errno ? errno : EIO;
        if (error != EINTR) return -1;
        ++stats_.interrupted;
    }
}

Status V4l2Source::open(const SourceSettings &settings)
{
    close();
    std::snprintf(name_, sizeof(name_), "%s", path_);
    fd_ = ops_.open(ops_.context, path_, O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) return fail(errno, "open");

    int error = 0;
    v4l2_capability caps{};
    if (xioctl(VIDIOC_QUERYCAP, &caps, error) < 0) {
        Status status = fail(error, "VIDIOC_QUERYCAP");
        close();
        return status;
    }
    std::snprintf(name_, sizeof(name_), "%s (%.40s)", path_, reinterpret_cast<const char *>(caps.card));
    const std::uint32_t deviceCaps = (caps.capabilities & V4L2_CAP_DEVICE_CAPS) ? caps.device_caps : caps.capabilities;
    if (!(deviceCaps & V4L2_CAP_VIDEO_CAPTURE) || !(deviceCaps & V4L2_CAP_STREAMING)) {
        Status status = Status::error(ENOTSUP, "%s: VIDIOC_QUERYCAP: not a single-planar streaming capture device "
                                               "(device caps 0x%08x)", name_, deviceCaps);
        close();
        return status;
    }
    Status status = negotiateFormat(settings);
    if (status) status = setFrameRate(settings.fps);
    if (status) status = mapBuffers();
    if (!status) close();
    return status;
}

Status V4l2Source::negotiateFormat(const SourceSettings &settings)
{
    bool offered[sizeof(kFormats) / sizeof(kFormats[0])] = {};
    int error = 0;
    for (std::uint32_t index = 0;; ++index) {
        v4l2_fmtdesc desc{};
        desc.index = index;
        desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (xioctl(VIDIOC_ENUM_FMT, &desc, error) < 0) {
            if (error == EINVAL) break;  // the end of the list
            return fail(error, "VIDIOC_ENUM_FMT");
        }
        for (std::size_t i = 0; i < sizeof(kFormats) / sizeof(kFormats[0]); ++i)
            if (kFormats[i].fourcc == desc.pixelformat) offered[i] = true;
    }
    const FormatChoice *choice = nullptr;
    for (std::size_t i = 0; i < sizeof(kFormats) / sizeof(kFormats[0]) && !choice; ++i)
        if (offered[i]) choice = &kFormats[i];
    if (!choice)
        return Status::error(ENOTSUP, "%s: VIDIOC_ENUM_FMT: none of GREY, NV12, NV21, YUV420, YVU420, YUYV, UYVY "
                                      "is offered", name_);

    v4l2_format format{};
    format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    format.fmt.pix.width = static_cast<std::uint32_t>(settings.width);
    format.fmt.pix.height = static_cast<std::uint32_t>(settings.height);
    format.fmt.pix.pixelformat = choice->fourcc;
    format.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(VIDIOC_S_FMT, &format, error) < 0) return fail(error, "VIDIOC_S_FMT");
    char fourcc[5];
    fourccText(format.fmt.pix.pixelformat, fourcc);
    if (format.fmt.pix.pixelformat != choice->fourcc) {
        char wanted[5];
        fourccText(choice->fourcc, wanted);
        return Status::error(ENOTSUP, "%s: VIDIOC_S_FMT: asked for %s, the driver chose %s", name_, wanted, fourcc);
    }
    if (format.fmt.pix.field != V4L2_FIELD_NONE && format.fmt.pix.field != V4L2_FIELD_ANY)
        return Status::error(ENOTSUP, "%s: VIDIOC_S_FMT: interlaced field order %u is not supported", name_,
                             format.fmt.pix.field);
    const int w = static_cast<int>(format.fmt.pix.width), h = static_cast<int>(format.fmt.pix.height);
    if (w <= 0 || h <= 0 || w > kMaxImageWidth || h > kMaxImageHeight)
        return Status::error(ERANGE, "%s: VIDIOC_S_FMT: the driver chose %d x %d, beyond kMaxImageWidth x "
                                     "kMaxImageHeight = %d x %d", name_, w, h, kMaxImageWidth, kMaxImageHeight);
    const int bytesPerPixel = choice->packed ? 2 : 1;
    const std::uint32_t minStride = static_cast<std::uint32_t>(w * bytesPerPixel);
    const std::uint32_t stride = format.fmt.pix.bytesperline ? format.fmt.pix.bytesperline : minStride;
    if (stride < minStride)
        return Status::error(EINVAL, "%s: VIDIOC_S_FMT: bytesperline %u is less than %u for %d pixels of %s", name_,
                             stride, minStride, w, fourcc);
    width_ = w;
    height_ = h;
    stride_ = static_cast<int>(stride);
    imageBytes_ = stride * static_cast<std::uint32_t>(h);
    pixelFormat_ = choice->fourcc;
    packed_ = choice->packed;
    packedFormat_ = choice->packedFormat;
    if (packed_)
        ET_TRY(copies_.resize(w, h));
    return Status::ok();
}

Status V4l2Source::setFrameRate(double fps)
{
    int error = 0;
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (fps > 0) {
        // 30000/1001 and the like: a denominator of 1000 keeps three decimals.
        parm.parm.capture.timeperframe.numerator = 1000;
        parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(fps * 1000));
        if (xioctl(VIDIOC_S_PARM, &parm, error) < 0) {
            // Drivers without rate control say so with ENOTTY or EINVAL.
            if (error != ENOTTY && error != EINVAL) return fail(error, "VIDIOC_S_PARM");
            parm = v4l2_streamparm{};
            parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
            if (xioctl(VIDIOC_G_PARM, &parm, error) < 0) parm.parm.capture.timeperframe = {};
        }
    }
    const v4l2_fract &t = parm.parm.capture.timeperframe;
    fps_ = t.numerator > 0 ? static_cast<double>(t.denominator) / t.numerator : 0.0;
    return Status::ok();
}

Status V4l2Source::mapBuffers()
{
    int error = 0;
    v4l2_requestbuffers request{};
    request.count = kBuffers;
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_REQBUFS, &request, error) < 0) return fail(error, "VIDIOC_REQBUFS");
    if (request.count < static_cast<std::uint32_t>(kMinBuffers) || request.count > static_cast<std::uint32_t>(kBuffers))
        return Status::error(ENOMEM, "%s: VIDIOC_REQBUFS: granted %u buffers, need %d..%d", name_, request.count,
                             kMinBuffers, kBuffers);
    bufferCount_ = static_cast<int>(request.count);
    for (int i = 0; i < bufferCount_; ++i) {
        v4l2_buffer buffer{};
        buffer.index = static_cast<std::uint32_t>(i);
        buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buffer.memory = V4L2_MEMORY_MMAP;
        if (xioctl(VIDIOC_QUERYBUF, &buffer, error) < 0) return fail(error, "VIDIOC_QUERYBUF");
        if (buffer.length < imageBytes_)
            return Status::error(EINVAL, "%s: VIDIOC_QUERYBUF: buffer %d has %u bytes, a frame needs %u", name_, i,
                                 buffer.length, imageBytes_);
        void *address = ops_.mmap(ops_.context, buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_,
                                  static_cast<off_t>(buffer.m.offset));
        if (address == MAP_FAILED) return fail(errno, "mmap");
        buffers_[i].address = address;
        buffers_[i].length = buffer.length;
        buffers_[i].queued = false;
    }
    return Status::ok();
}

Status V4l2Source::queue(int index)
{
    v4l2_buffer buffer{};
    buffer.index = static_cast<std::uint32_t>(index);
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    int error = 0;
    if (xioctl(VIDIOC_QBUF, &buffer, error) < 0) return fail(error, "VIDIOC_QBUF");
    buffers_[index].queued = true;
    return Status::ok();
}

Status V4l2Source::start()
{
    if (fd_ < 0) return Status::error(EBADF, "%s: start() before open()", name_);
    if (streaming_) return Status::ok();
    for (int i = 0; i < bufferCount_; ++i)
        if (!buffers_[i].queued) ET_TRY(queue(i));
    copies_.releaseAll();
    int error = 0;
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(VIDIOC_STREAMON, &type, error) < 0) return fail(error, "VIDIOC_STREAMON");
    streaming_ = true;
    sequenceGaps_.reset();
    return Status::ok();
}

Expected<Frame> V4l2Source::waitFrame(int timeoutMs)
{
    if (!streaming_) return Status::error(EINVAL, "%s: waitFrame() while not streaming", name_);
    int copy = -1;
    if (packed_) {
        copy = copies_.free();
        if (copy < 0) return Status::error(EBUSY, "%s: both luma copies are held: release a frame first", name_);
    }
    const std::int64_t deadline = monotonicNowNs() + static_cast<std::int64_t>(timeoutMs) * 1000000LL;
    for (;;) {
        const std::int64_t left = deadline - monotonicNowNs();
        const int waitMs = left > 0 ? static_cast<int>((left + 999999) / 1000000) : 0;
        pollfd pfd{fd_, POLLIN, 0};
        const int ready = ops_.poll(ops_.context, &pfd, 1, waitMs);
        if (ready < 0) {
            if (errno == EINTR) {
                ++stats_.interrupted;
                continue;
            }
            return fail(errno, "poll");
        }
        if (ready == 0) {
            if (timeoutMs > 0) ++stats_.timeouts;  // a zero timeout is a poll, not a wait
            return Status::error(ETIMEDOUT, "%s: no frame within %d ms", name_, timeoutMs);
        }
        // POLLERR also ends here: VIDIOC_DQBUF then says what happened.
        v4l2_buffer buffer{};
        buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buffer.memory = V4L2_MEMORY_MMAP;
        int error = 0;
        if (xioctl(VIDIOC_DQBUF, &buffer, error) < 0) {
            if (error == EAGAIN) {
                ++stats_.wouldBlock;
                if (monotonicNowNs() >= deadline) {
                    if (timeoutMs > 0) ++stats_.timeouts;
                    return Status::error(ETIMEDOUT, "%s: no frame within %d ms", name_, timeoutMs);
                }
                continue;
            }
            return fail(error, "VIDIOC_DQBUF");
        }
        const int index = static_cast<int>(buffer.index);
        if (index < 0 || index >= bufferCount_)
            return Status::error(EIO, "%s: VIDIOC_DQBUF: buffer index %d of %d", name_, index, bufferCount_);
        buffers_[index].queued = false;

        // A forward jump is frames the driver dropped; a repeated or older
        // number is not.
        stats_.dropped += sequenceGaps_.next(buffer.sequence);

        if ((buffer.flags & V4L2_BUF_FLAG_ERROR) || buffer.bytesused < imageBytes_) {
            ++stats_.errorFrames;
            ET_TRY(queue(index));
            char format[5];
            fourccText(pixelFormat_, format);
            if (buffer.flags & V4L2_BUF_FLAG_ERROR)
                return Status::error(EBADMSG, "%s: VIDIOC_DQBUF: frame %u (buffer %d) is flagged as corrupt "
                                              "(V4L2_BUF_FLAG_ERROR): skipped", name_, buffer.sequence, index);
            return Status::error(EBADMSG, "%s: VIDIOC_DQBUF: frame %u (buffer %d) holds %u bytes, a %d x %d %s "
                                          "frame needs %u: skipped", name_, buffer.sequence, index, buffer.bytesused,
                                 width_, height_, format, imageBytes_);
        }
        Frame frame;
        frame.width = width_;
        frame.height = height_;
        frame.sequence = buffer.sequence;
        const bool monotonic =
            (buffer.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
        frame.timestampNs = monotonic ? static_cast<std::int64_t>(buffer.timestamp.tv_sec) * 1000000000LL +
                                            static_cast<std::int64_t>(buffer.timestamp.tv_usec) * 1000LL
                                      : monotonicNowNs();
        const auto *data = static_cast<const std::uint8_t *>(buffers_[index].address);
        if (packed_) {
            ET_TRY(copies_.deliver(copy, packedFormat_, data, stride_, kBuffers, frame, [&] { return queue(index); }));
        } else {
            frame.luma = data;
            frame.stride = stride_;
            frame.slot = index;
        }
        ++stats_.frames;
        return frame;
    }
}

Status V4l2Source::release(const Frame &frame)
{
    if (copies_.release(frame.slot - kBuffers)) return Status::ok();
    if (frame.slot < 0 || frame.slot >= bufferCount_ || buffers_[frame.slot].queued)
        return Status::error(EINVAL, "%s: release of frame %u, which is not held (slot %d)", name_, frame.sequence,
                             frame.slot);
    if (!streaming_) return Status::ok();  // queued again at the next start()
    return queue(frame.slot);
}

Status V4l2Source::stop()
{
    if (!streaming_) return Status::ok();
    streaming_ = false;
    for (int i = 0; i < bufferCount_; ++i) buffers_[i].queued = false;  // STREAMOFF dequeues every buffer
    copies_.releaseAll();
    int error = 0;
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(VIDIOC_STREAMOFF, &type, error) < 0) return fail(error, "VIDIOC_STREAMOFF");
    return Status::ok();
}

void V4l2Source::unmapBuffers()
{
    for (int i = 0; i < bufferCount_; ++i) {
        if (buffers_[i].address) (void)ops_.munmap(ops_.context, buffers_[i].address, buffers_[i].length);
        buffers_[i] = Buffer{};
    }
    if (bufferCount_ > 0 && fd_ >= 0) {
        // Frees the driver's buffers; a device that has gone cannot, and need not.
        v4l2_requestbuffers request{};
        request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        request.memory = V4L2_MEMORY_MMAP;
        int error = 0;
        (void)xioctl(VIDIOC_REQBUFS, &request, error);
    }
    bufferCount_ = 0;
}

void V4l2Source::close()
{
    if (fd_ < 0) return;
    (void)stop();
    unmapBuffers();
    (void)ops_.close(ops_.context, fd_);
    fd_ = -1;
    sequenceGaps_.reset();
}

}  // namespace eigentrack::hal
