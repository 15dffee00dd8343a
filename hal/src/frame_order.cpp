#include "eigentrack/hal/frame_order.hpp"

namespace eigentrack::hal {

const char *frameOrderName(FrameOrder order)
{
    switch (order) {
    case FrameOrder::First: return "first";
    case FrameOrder::Next: return "next";
    case FrameOrder::Gap: return "gap";
    case FrameOrder::Renumbered: return "renumbered";
    case FrameOrder::Duplicate: return "duplicate";
    case FrameOrder::Backwards: return "backwards";
    case FrameOrder::Restart: return "restart";
    }
    return "?";
}

void FrameOrderCheck::reset()
{
    have_ = false;
    backwardsRun_ = 0;
}

FrameOrderResult FrameOrderCheck::check(std::uint32_t sequence, std::int64_t timestampNs, long long skipped)
{
    FrameOrderResult result;
    result.lastSequence = sequence_;
    result.lastTimestampNs = timestampNs_;
    if (!have_) {
        result.order = FrameOrder::First;
    } else if (sequence == sequence_ && timestampNs == timestampNs_) {
        result.order = FrameOrder::Duplicate;
    } else if (timestampNs <= timestampNs_) {
        // A late old frame stays one; a run of frames that go on from each
        // other is a clock that went back, and waiting would lose them all.
        backwardsRun_ = backwardsRun_ > 0 && timestampNs > backwardsNs_ ? backwardsRun_ + 1 : 1;
        backwardsNs_ = timestampNs;
        result.order = backwardsRun_ >= kBackwardsRestart ? FrameOrder::Restart : FrameOrder::Backwards;
    } else {
        // Unsigned: the counter may wrap; a step of 2^31 or more is backwards.
        const std::uint32_t step = sequence - sequence_;
        const std::uint32_t expected = 1u + static_cast<std::uint32_t>(skipped > 0 ? skipped : 0);
        if (step == 0 || step >= 0x80000000u) {
            result.order = FrameOrder::Renumbered;
        } else if (step > expected) {
            result.order = FrameOrder::Gap;
            result.missing = step - expected;
        } else {
            result.order = FrameOrder::Next;
        }
    }
    if (result.accepted()) {
        have_ = true;
        sequence_ = sequence;
        timestampNs_ = timestampNs;
        backwardsRun_ = 0;
    }
    return result;
}

}  // namespace eigentrack::hal
