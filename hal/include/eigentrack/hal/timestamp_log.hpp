#pragma once
// The sidecar of a recording: one line per recorded frame with its index in
// the Y4M file, the source's sequence number and its capture time, so that
// drops and timing can be seen when the frames are replayed on the host.
//
//   # eigentrack frames v1: frame,sequence,timestamp_ns (CLOCK_MONOTONIC)
//   0,1041,81234567890123
//   1,1043,81234634556789

#include <cstdint>
#include <cstdio>

#include "eigentrack/status.hpp"

namespace eigentrack::hal {

class TimestampLog {
public:
    TimestampLog() = default;
    ~TimestampLog() { (void)close(); }
    TimestampLog(const TimestampLog &) = delete;
    TimestampLog &operator=(const TimestampLog &) = delete;

    Status open(const char *path);
    Status append(int frame, std::uint32_t sequence, std::int64_t timestampNs);
    Status close();

private:
    std::FILE *file_ = nullptr;
    char name_[128] = {};
};

}  // namespace eigentrack::hal
