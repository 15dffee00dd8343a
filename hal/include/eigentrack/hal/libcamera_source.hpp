#pragma once
// A libcamera camera (Raspberry Pi camera modules, USB cameras through
// libcamera's UVC pipeline, the vimc test driver), chosen by index or id.
//
// One viewfinder stream in the first format the camera offers of R8, NV12,
// NV21, YUV420, YVU420 (luma plane used in place), YUYV, UYVY, BGR888,
// RGB888 (luma computed into one of two fixed buffers, the request queued
// again at once). Buffers come from FrameBufferAllocator, one request per
// buffer, re-queued with Request::reuse(). libcamera completes requests on
// its own thread: the handler only pushes the request's index into a
// lock-free queue and writes an eventfd, never blocking; waitFrame() polls
// the eventfd. A camera that disconnects reports -ENODEV.
//
// libcamera allocates inside open() and on its own threads; this class
// allocates only in open() (the camera manager and the requests).

#include "eigentrack/hal/frame_source.hpp"
#include "eigentrack/hal/luma_copies.hpp"

namespace eigentrack::hal {

class LibcameraSource final : public FrameSource {
public:
    // target: a camera index ("0") or a libcamera camera id; kept.
    explicit LibcameraSource(const char *target) : target_(target) {}
    ~LibcameraSource() override { close(); }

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

    // The negotiated libcamera format, e.g. "NV12", "BGR888".
    const char *pixelFormatName() const { return formatName_; }
    bool inPlace() const { return !packed_; }

    struct Impl;

private:
    static constexpr int kCopySlot = 1000;  // Frame::slot of luma copy i is kCopySlot + i

    const char *target_;
    Impl *impl_ = nullptr;
    char name_[96] = {};
    char formatName_[16] = {};
    int width_ = 0;
    int height_ = 0;
    double fps_ = 0;
    bool packed_ = false;
    SequenceGaps sequenceGaps_;
    LumaCopies copies_;
    SourceStats stats_;
};

}  // namespace eigentrack::hal
