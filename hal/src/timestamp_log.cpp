#include "eigentrack/hal/timestamp_log.hpp"

#include <cstring>

namespace eigentrack::hal {

Status TimestampLog::open(const char *path)
{
    (void)close();
    std::snprintf(name_, sizeof(name_), "%s", path);
    file_ = std::fopen(path, "w");
    if (!file_) return Status::error(errno, "%s: cannot create: %s", name_, std::strerror(errno));
    if (std::fprintf(file_, "# eigentrack frames v1: frame,sequence,timestamp_ns (CLOCK_MONOTONIC)\n") < 0)
        return Status::error(EIO, "%s: write failed", name_);
    return Status::ok();
}

Status TimestampLog::append(int frame, std::uint32_t sequence, std::int64_t timestampNs)
{
    if (!file_) return Status::error(EBADF, "timestamp log: append() before open()");
    if (std::fprintf(file_, "%d,%u,%lld\n", frame, sequence, static_cast<long long>(timestampNs)) < 0)
        return Status::error(EIO, "%s: write of frame %d failed", name_, frame);
    return Status::ok();
}

Status TimestampLog::close()
{
    if (!file_) return Status::ok();
    const bool failed = std::ferror(file_) != 0;
    const bool closeFailed = std::fclose(file_) != 0;
    file_ = nullptr;
    if (failed || closeFailed) return Status::error(EIO, "%s: write failed (disk full?)", name_);
    return Status::ok();
}

}  // namespace eigentrack::hal
