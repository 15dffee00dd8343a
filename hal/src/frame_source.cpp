#include "eigentrack/hal/frame_source.hpp"

#include <time.h>

namespace eigentrack::hal {

std::int64_t monotonicNowNs()
{
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    return static_cast<std::int64_t>(now.tv_sec) * 1000000000LL + now.tv_nsec;
}

Expected<Frame> waitNewestFrame(FrameSource &source, int timeoutMs, long long &skipped, Status *corrupt)
{
    Expected<Frame> newest = source.waitFrame(timeoutMs);
    if (!newest) return newest;
    for (;;) {
        Expected<Frame> newer = source.waitFrame(0);
        // Nothing newer, or the next one failed: deliver what we have; a
        // lasting failure shows again at the next wait. A corrupt frame has
        // been consumed, so its report is handed over now or never.
        if (!newer) {
            if (corrupt && isCorruptFrame(newer.status())) *corrupt = newer.status();
            return newest;
        }
        ET_TRY(source.release(*newest));
        ++skipped;
        newest = newer;
    }
}

}  // namespace eigentrack::hal
