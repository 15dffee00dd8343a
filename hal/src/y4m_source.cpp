#include "eigentrack/hal/y4m_source.hpp"

#include <time.h>

#include <cmath>

namespace eigentrack::hal {

namespace {

void sleepUntil(std::int64_t deadlineNs)
{
    timespec t{};
    t.tv_sec = static_cast<time_t>(deadlineNs / 1000000000LL);
    t.tv_nsec = static_cast<long>(deadlineNs % 1000000000LL);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
    }
}

}  // namespace

Status Y4mSource::open(const SourceSettings &)
{
    close();
    ET_TRY(reader_.open(path_));
    if (reader_.frameRateNum() <= 0 || reader_.frameRateDen() <= 0)
        return Status::error(EINVAL, "%s: frame rate %d:%d cannot pace frames", path_, reader_.frameRateNum(),
                             reader_.frameRateDen());
    for (auto &buffer : buffers_) ET_TRY(buffer.resize(reader_.width(), reader_.height()));
    periodNs_ = std::llround(1e9 * reader_.frameRateDen() / reader_.frameRateNum());
    fileFrames_ = reader_.frameCount();
    exhausted_ = false;
    if (options_.loop && fileFrames_ == 0) return Status::error(EINVAL, "%s: no frames to loop over", path_);
    return Status::ok();
}

Status Y4mSource::start()
{
    if (!reader_.isOpen()) return Status::error(EBADF, "%s: start() before open()", path_);
    if (started_) return Status::ok();
    for (bool &held : held_) held = false;
    started_ = true;
    startNs_ = monotonicNowNs();
    return Status::ok();
}

int Y4mSource::freeSlot() const
{
    for (int i = 0; i < kBuffers; ++i)
        if (!held_[i]) return i;
    return -1;
}

// Reads the next frame of the file into a buffer, starting the file again
// at its end when looping.
Status Y4mSource::readInto(int slot)
{
    if (exhausted_) {
        if (!options_.loop)
            return Status::error(ENODATA, "%s: end of stream after %d frames", path_, fileFrames_ > 0 ? fileFrames_ : 0);
        exhausted_ = false;
        ET_TRY(reader_.seekFrame(0));
    }
    Status status = reader_.readFrame(buffers_[slot]);
    if (isEndOfStream(status) && options_.loop) {
        ET_TRY(reader_.seekFrame(0));
        status = reader_.readFrame(buffers_[slot]);
    }
    return status;
}

// A damaged or cut frame: frames have a fixed size, so in a seekable file
// the next one starts where the arithmetic says, whatever this one held.
// The frame's number is used up, as a camera's would be.
Status Y4mSource::skipDamagedFrame(const Status &damage)
{
    if (fileFrames_ < 0) return damage;  // a pipe: no way to find the next frame
    ++stats_.errorFrames;
    ++next_;
    const int following = reader_.nextFrameIndex() + 1;
    if (following < fileFrames_) ET_TRY(reader_.seekFrame(following));
    else exhausted_ = true;  // the cut last frame: the next read is the end (or the start, looping)
    return Status::error(EBADMSG, "%s", damage.message());
}

Expected<Frame> Y4mSource::waitFrame(int timeoutMs)
{
    if (!started_) return Status::error(EINVAL, "%s: waitFrame() while not started", path_);
    const int slot = freeSlot();
    if (slot < 0) return Status::error(EBUSY, "%s: both buffers are held: release a frame first", path_);

    std::int64_t timestamp = 0;
    if (options_.paced) {
        const std::int64_t now = monotonicNowNs();
        // Frames whose successor is already due are lost, as on a camera.
        const long long due = (now - startNs_) / periodNs_;
        if (due > next_) {
            const long long lost = due - next_;
            if (fileFrames_ > 0) {
                const long long index = reader_.nextFrameIndex() + lost;
                if (options_.loop || index < fileFrames_)
                    ET_TRY(reader_.seekFrame(static_cast<int>(options_.loop ? index % fileFrames_ : index)));
                else
                    exhausted_ = true;  // past the end: the next read reports it
            } else {
                for (long long i = 0; i < lost; ++i) ET_TRY(readInto(slot));
            }
            stats_.dropped += lost;
            next_ = due;
        }
        const std::int64_t dueNs = startNs_ + next_ * periodNs_;
        if (dueNs > now + static_cast<std::int64_t>(timeoutMs) * 1000000LL) {
            if (timeoutMs > 0) {
                sleepUntil(now + static_cast<std::int64_t>(timeoutMs) * 1000000LL);
                ++stats_.timeouts;  // a zero timeout is a poll, not a wait
            }
            return Status::error(ETIMEDOUT, "%s: no frame within %d ms", path_, timeoutMs);
        }
        sleepUntil(dueNs);
        timestamp = dueNs;
    } else {
        // On demand: ready once the consumer holds nothing.
        if (held_[0] || held_[1]) return Status::error(ETIMEDOUT, "%s: unpaced, the next frame follows a release", path_);
    }

    const Status read = readInto(slot);
    if (!read) return isEndOfStream(read) ? read : skipDamagedFrame(read);
    if (!options_.paced) timestamp = monotonicNowNs();
    held_[slot] = true;
    Frame frame;
    frame.luma = buffers_[slot].view().data;
    frame.stride = reader_.width();
    frame.width = reader_.width();
    frame.height = reader_.height();
    frame.sequence = static_cast<std::uint32_t>(next_);
    frame.timestampNs = timestamp;
    frame.slot = slot;
    ++next_;
    ++stats_.frames;
    return frame;
}

Status Y4mSource::release(const Frame &frame)
{
    if (frame.slot < 0 || frame.slot >= kBuffers || !held_[frame.slot])
        return Status::error(EINVAL, "%s: release of frame %u, which is not held (slot %d)", path_, frame.sequence,
                             frame.slot);
    held_[frame.slot] = false;
    return Status::ok();
}

Status Y4mSource::stop()
{
    started_ = false;
    for (bool &held : held_) held = false;
    return Status::ok();
}

void Y4mSource::close()
{
    (void)stop();
    reader_.close();
    next_ = 0;
    exhausted_ = false;
}

}  // namespace eigentrack::hal
