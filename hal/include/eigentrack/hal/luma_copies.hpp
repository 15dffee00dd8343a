#pragma once
// The luma copies of a source whose pixel format cannot be used in place
// (YUYV, RGB): a fixed set of frame buffers, each free or held by the
// consumer until it releases the frame. Shared by V4l2Source and
// LibcameraSource; a copy's Frame::slot is the source's first copy slot plus
// its index.

#include <cstdint>

#include "eigentrack/capacity.hpp"
#include "eigentrack/hal/frame_source.hpp"
#include "eigentrack/hal/luma_conversion.hpp"
#include "eigentrack/image.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack::hal {

class LumaCopies {
public:
    static constexpr int kCount = 2;

    Status resize(int width, int height)
    {
        for (auto &copy : copies_) ET_TRY(copy.resize(width, height));
        return Status::ok();
    }
    void releaseAll()
    {
        for (bool &h : held_) h = false;
    }
    // A free copy's index, or −1 when the consumer holds them all.
    int free() const
    {
        for (int i = 0; i < kCount; ++i)
            if (!held_[i]) return i;
        return -1;
    }
    // Marks copy i held and returns its pixels.
    ImageView<std::uint8_t> hold(int i)
    {
        held_[i] = true;
        return copies_[i].view();
    }
    // Releases copy i when it is held; false otherwise.
    bool release(int i)
    {
        if (i < 0 || i >= kCount || !held_[i]) return false;
        held_[i] = false;
        return true;
    }
    // Converts a packed device buffer into copy i, hands the buffer back to
    // the device at once (requeue() -> Status), and points the frame at the
    // copy, whose slot is firstSlot + i. The buffer goes back before the
    // consumer sees the frame, so a slow consumer never starves the device;
    // when it cannot go back, the copy is freed and the error returned.
    template <typename Requeue>
    Status deliver(int i, PackedFormat format, const std::uint8_t *packed, int stride, int firstSlot, Frame &frame,
                   Requeue requeue)
    {
        const ImageView<std::uint8_t> luma = hold(i);
        extractLuma(format, packed, stride, luma);
        const Status requeued = requeue();
        if (!requeued) {
            release(i);
            return requeued;
        }
        frame.luma = luma.data;
        frame.stride = luma.stride;
        frame.slot = firstSlot + i;
        return Status::ok();
    }

private:
    bool held_[kCount] = {};
    ImageBuffer<std::uint8_t, kMaxImagePixels> copies_[kCount];
};

}  // namespace eigentrack::hal
