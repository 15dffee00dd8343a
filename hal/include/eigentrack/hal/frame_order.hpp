#pragma once
// Checks each delivered frame against the last one accepted, before the
// tracker sees it: the tracker measures motion from one frame to the next,
// so a frame that repeats or goes back in time must never reach it as
// motion, and a gap must be known.
//
// Capture time decides the order, because motion happens in time and the
// sequence number is only the source's counter:
//
//   timestamp after the last accepted one, sequence + 1         Next
//   timestamp after, sequence jumps forward                      Gap
//   timestamp after, sequence the same or lower (a driver        Renumbered
//     that restarted its count, or does not count)
//   the same sequence and the same timestamp (delivered twice)   Duplicate
//   timestamp not after the last accepted one                    Backwards
//   kBackwardsRestart Backwards frames in a row, each after       Restart
//     the one before (the clock itself went back)
//
// Duplicate and Backwards frames are to be discarded; the others are
// accepted and become the reference for the next check. Restart is the
// start of a new time line: the caller starts tracking again.

#include <cstdint>

namespace eigentrack::hal {

enum class FrameOrder { First, Next, Gap, Renumbered, Duplicate, Backwards, Restart };

const char *frameOrderName(FrameOrder order);

struct FrameOrderResult {
    FrameOrder order = FrameOrder::First;
    std::uint32_t missing = 0;        // Gap: sequence numbers neither delivered nor skipped
    std::uint32_t lastSequence = 0;   // of the frame compared with
    std::int64_t lastTimestampNs = 0;

    bool accepted() const { return order != FrameOrder::Duplicate && order != FrameOrder::Backwards; }
};

class FrameOrderCheck {
public:
    static constexpr int kBackwardsRestart = 3;

    // The next frame is First (after opening or restarting a source).
    void reset();
    // skipped: frames the caller consumed since the last check without
    // checking them (released unseen for a newer one, or corrupt); their
    // sequence numbers are no gap.
    FrameOrderResult check(std::uint32_t sequence, std::int64_t timestampNs, long long skipped);

private:
    bool have_ = false;
    std::uint32_t sequence_ = 0;
    std::int64_t timestampNs_ = 0;
    int backwardsRun_ = 0;  // Backwards frames in a row, each after the one before
    std::int64_t backwardsNs_ = 0;
};

}  // namespace eigentrack::hal
