#pragma once
// One interface for every camera: open with a requested size and rate,
// start, wait for frames, release each one, stop. A frame is a view of the
// 8-bit luma plane that stays valid until it is released; the buffers behind
// it are fixed when the source opens, so nothing allocates per frame.
//
// Errors are Status values with negative errno codes. Three of them are
// part of the contract, because the caller acts on them:
//   -ETIMEDOUT  no frame within the timeout (wait again);
//   -ENODATA    a recorded source has no more frames (isEndOfStream());
//   -ENODEV     the device has gone (unplugged): close and reopen later;
//   -EBADMSG    one frame was corrupt (flagged by the driver, short, or a
//               damaged record in a file) and has been skipped; the stream
//               goes on, the next wait delivers the frame after it.
// Anything else is a failure whose message names the device and the call.

#include <cstdint>

#include "eigentrack/image.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack::hal {

struct SourceSettings {
    int width = 320;
    int height = 240;
    double fps = 30.0;  // requested rate; a camera may choose a near one
};

struct Frame {
    const std::uint8_t *luma = nullptr;
    int stride = 0;  // bytes from one row's start to the next
    int width = 0;
    int height = 0;
    std::uint32_t sequence = 0;   // the source's frame counter; gaps are drops
    std::int64_t timestampNs = 0; // CLOCK_MONOTONIC at capture
    int slot = -1;                // the source's buffer; for release()

    ImageView<const std::uint8_t> view() const { return ImageView<const std::uint8_t>(luma, width, height, stride); }
};

// Counters a source keeps from start(); they never reset on their own.
struct SourceStats {
    long long frames = 0;          // delivered by waitFrame
    long long dropped = 0;         // missing from the sequence numbers
    long long errorFrames = 0;     // corrupt (flagged, short, damaged in the file), skipped: each one -EBADMSG
    long long timeouts = 0;        // waits (timeout > 0) that timed out
    long long wouldBlock = 0;      // EAGAIN from a ready device (spurious wake-ups)
    long long interrupted = 0;     // EINTR, retried
};

// Counts the frames missing from a source's sequence numbers. Only a
// forward step counts and moves the reference, so a number that repeats or
// goes back (a frame delivered twice, or out of order) is no drop and
// causes none; the cost is that a driver restarting its count mid-stream
// shows no drops until it passes its old number.
class SequenceGaps {
public:
    void reset() { have_ = false; }
    // The frames missing just before this one.
    std::uint32_t next(std::uint32_t sequence)
    {
        const std::uint32_t step = sequence - last_;  // unsigned: the counter may wrap
        if (have_ && (step == 0 || step >= 0x80000000u)) return 0;
        const bool had = have_;
        have_ = true;
        last_ = sequence;
        return had ? step - 1 : 0;
    }

private:
    bool have_ = false;
    std::uint32_t last_ = 0;
};

class FrameSource {
public:
    virtual ~FrameSource() = default;

    // Opens the device or file and fixes its format and buffers. The size
    // may differ from the one asked for (a file has its own): read width()
    // and height() afterwards.
    virtual Status open(const SourceSettings &settings) = 0;
    virtual Status start() = 0;
    // The next frame, or -ETIMEDOUT after timeoutMs (0 polls once).
    virtual Expected<Frame> waitFrame(int timeoutMs) = 0;
    // Gives the frame's buffer back to the source.
    virtual Status release(const Frame &frame) = 0;
    // Stops streaming; every frame not yet released becomes invalid.
    virtual Status stop() = 0;
    // Releases everything open() took; safe to call at any time.
    virtual void close() = 0;

    virtual int width() const = 0;
    virtual int height() const = 0;
    virtual double frameRate() const = 0;  // as negotiated; 0 when unknown
    virtual const SourceStats &stats() const = 0;
    // What the source is, for messages: "/dev/video0 (vivid)", "clip.y4m".
    virtual const char *name() const = 0;
};

// The newest frame available: waits up to timeoutMs for one, then takes
// every further frame that is already there, releasing the older ones.
// skipped counts the frames released unseen. A corrupt frame met after the
// first one ends the search; when corrupt is given, it receives that
// frame's -EBADMSG (and stays ok otherwise), so that it can be reported.
Expected<Frame> waitNewestFrame(FrameSource &source, int timeoutMs, long long &skipped, Status *corrupt = nullptr);

inline bool isTimeout(const Status &status)
{
    return status.code() == -ETIMEDOUT;
}

inline bool isDeviceGone(const Status &status)
{
    return status.code() == -ENODEV;
}

inline bool isCorruptFrame(const Status &status)
{
    return status.code() == -EBADMSG;
}

// CLOCK_MONOTONIC now, in nanoseconds.
std::int64_t monotonicNowNs();

}  // namespace eigentrack::hal
