#pragma once
// A V4L2 capture device (webcams, the Raspberry Pi's unicam/bcm2835 nodes,
// the kernel's vivid test driver) through memory-mapped streaming.
//
// Format: the first the device offers of GREY, NV12, NV21, YUV420, YVU420
// (their luma plane comes first and is used in place, no copy), else YUYV or
// UYVY (luma extracted into one of two fixed buffers at once, and the
// device's buffer queued again right away). Single-planar capture only.
// The rate is asked for with VIDIOC_S_PARM. kBuffers buffers are mapped at
// open(); waitFrame polls with the timeout, retries EINTR, counts EAGAIN,
// timeouts, frames flagged V4L2_BUF_FLAG_ERROR or shorter than the format
// (each skipped, requeued and reported as -EBADMSG naming the sizes) and
// gaps in the driver's sequence numbers (drops). A device that has gone
// reports -ENODEV.

#include <cstdint>

#include "eigentrack/hal/device_ops.hpp"
#include "eigentrack/hal/frame_source.hpp"
#include "eigentrack/hal/luma_copies.hpp"
#include "eigentrack/hal/luma_conversion.hpp"

namespace eigentrack::hal {

class V4l2Source final : public FrameSource {
public:
    static constexpr int kBuffers = 4;     // asked for; at least kMinBuffers must be granted
    static constexpr int kMinBuffers = 3;

    // path is kept (it must outlive the source).
    explicit V4l2Source(const char *path, const DeviceOps &ops = systemDeviceOps()) : path_(path), ops_(ops) {}
    ~V4l2Source() override { close(); }

    Status open(const SourceSettings &settings) override;
    Status start() override;
    Expected<Frame> waitFrame(int timeoutMs) override;
    Status release(const Frame &frame) override;
    Status stop() override;
    void close() override;

    int width() const override { return width_; }
    int height() const override { return height_; }
    double frameRate() const override { return fps_; }
    const SourceStats &stats() const override { return stats_; }
    const char *name() const override { return name_; }

    // The negotiated V4L2 fourcc (V4L2_PIX_FMT_*) and buffers granted.
    std::uint32_t pixelFormat() const { return pixelFormat_; }
    int bufferCount() const { return bufferCount_; }
    // True when the luma plane is used in place (no copy per frame).
    bool inPlace() const { return !packed_; }

private:
    struct Buffer {
        void *address = nullptr;
        std::size_t length = 0;
        bool queued = false;
    };

    Status fail(int error, const char *call) const;
    int xioctl(unsigned long request, void *arg, int &error);
    Status negotiateFormat(const SourceSettings &settings);
    Status setFrameRate(double fps);
    Status mapBuffers();
    Status queue(int index);
    void unmapBuffers();

    const char *path_;
    DeviceOps ops_;
    char name_[96] = {};
    int fd_ = -1;
    bool streaming_ = false;
    int width_ = 0;
    int height_ = 0;
    int stride_ = 0;
    std::uint32_t imageBytes_ = 0;  // bytes a complete frame needs
    double fps_ = 0;
    std::uint32_t pixelFormat_ = 0;
    bool packed_ = false;
    PackedFormat packedFormat_ = PackedFormat::Yuyv;
    Buffer buffers_[kBuffers];
    int bufferCount_ = 0;
    SequenceGaps sequenceGaps_;
    bool monotonicTimestamps_ = true;
    // Packed formats: luma copies (Frame::slot is kBuffers + the copy's index).
    LumaCopies copies_;
    SourceStats stats_;
};

}  // namespace eigentrack::hal
