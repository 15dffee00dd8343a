#pragma once
// Recorded frames as a camera: a Y4M file read with the core's Y4mReader.
//
// Paced, frame i is due at start() + i / fps (its timestamp), and a
// consumer that falls behind loses the frames whose successor is already
// due, as a camera would (they show as gaps in the sequence numbers).
// Unpaced, the file delivers as fast as it is read, one frame at a time: a
// frame is ready whenever the previous one has been released, so nothing is
// ever dropped. With looping, the end of the file starts it again and the
// sequence numbers go on.
//
// A damaged frame (a bad FRAME marker, a header without its end, a frame
// cut short) is reported as -EBADMSG with the reader's message, which names
// the file, the frame and the byte, and counted in errorFrames; in a
// seekable file the next wait goes on with the frame after it (frames have
// a fixed size). In a pipe there is no way to find the next frame: the
// reader's error is returned as it is, and the stream is over.

#include "eigentrack/hal/frame_source.hpp"
#include "eigentrack/y4m.hpp"

namespace eigentrack::hal {

struct Y4mSourceOptions {
    bool paced = true;
    bool loop = false;
};

class Y4mSource final : public FrameSource {
public:
    // Two buffers: one held by the consumer, one for the next frame.
    static constexpr int kBuffers = 2;

    // path is kept (it must outlive the source).
    Y4mSource(const char *path, const Y4mSourceOptions &options) : path_(path), options_(options) {}
    ~Y4mSource() override { close(); }

    // The file's own size and rate win over settings.
    Status open(const SourceSettings &settings) override;
    Status start() override;
    Expected<Frame> waitFrame(int timeoutMs) override;
    Status release(const Frame &frame) override;
    Status stop() override;
    void close() override;

    int width() const override { return reader_.width(); }
    int height() const override { return reader_.height(); }
    double frameRate() const override { return reader_.isOpen() ? reader_.frameRate() : 0.0; }
    const SourceStats &stats() const override { return stats_; }
    const char *name() const override { return path_; }

private:
    Status readInto(int slot);
    Status skipDamagedFrame(const Status &damage);
    int freeSlot() const;

    const char *path_;
    Y4mSourceOptions options_;
    Y4mReader reader_;
    bool started_ = false;
    bool held_[kBuffers] = {};
    ImageBuffer<std::uint8_t, kMaxImagePixels> buffers_[kBuffers];
    std::int64_t startNs_ = 0;
    std::int64_t periodNs_ = 0;
    long long next_ = 0;  // sequence number of the next frame to deliver
    int fileFrames_ = -1; // frames in the file (-1: not seekable)
    bool exhausted_ = false;  // positioned past the last whole frame
    SourceStats stats_;
};

}  // namespace eigentrack::hal
