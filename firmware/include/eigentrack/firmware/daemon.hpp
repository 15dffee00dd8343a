#pragma once
// eigentrackd's main loop (docs/firmware.md): capture → track → complete →
// emit, on the newest frame, with fault handling.
//
//   capture   the newest frame the source has (older ones are skipped and
//             counted); a source that fails is closed and reopened with
//             exponential backoff; a frame of the wrong size, a duplicate
//             or one that goes back in time is discarded, a gap or a late
//             frame is noted (hal::FrameOrderCheck);
//   track,    the core's PostureTracker: the gradient tracker, then the
//   complete  posture eigenbasis for the joints the image does not show
//             (when a basis is configured), as `eigentrack track` does;
//             a pose that is not finite, a residual or a root step beyond
//             the configured bounds is divergence: the tracker restarts
//             from the last good pose, on this frame and again on the next;
//   emit      a JSON line, a BVH frame (flushed every few frames so that
//             the file is complete after a crash, closed with its frame
//             count on SIGINT/SIGTERM), a VMC bundle over UDP (never blocks).
// Every few seconds a stats line: frame rate, latency from capture to
// output, skips, drops, faults, tracker health. Each fault is reported once
// per occurrence: one line when it starts, one when it clears
// (kFaultClearFrames good frames later), not one per frame.
//
// The object owns every buffer (5.3 MiB at 640 × 480): make it
// static. Nothing allocates after setUp() (tests/firmware_allocation_test).

#include <csignal>
#include <cstdio>
#include <cstring>

#include "eigentrack/bvh.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/eigen_basis.hpp"
#include "eigentrack/firmware/config.hpp"
#include "eigentrack/firmware/vmc_sender.hpp"
#include "eigentrack/gradient_tracker.hpp"
#include "eigentrack/hal/any_source.hpp"
#include "eigentrack/hal/frame_order.hpp"
#include "eigentrack/posture_tracker.hpp"

namespace eigentrack::firmware {

struct DaemonStats {
    long long frames = 0;        // tracked and emitted
    long long skipped = 0;       // older frames released unseen for a newer one
    long long dropped = 0;       // gaps in the source's sequence numbers
    long long errorFrames = 0;   // corrupt frames the source skipped
    long long timeouts = 0;      // waits without a frame
    long long sourceFaults = 0;  // source failures (each followed by reopening)
    long long reopened = 0;      // successful reopenings
    long long divergences = 0;   // resets to the last good pose
    long long lostFrames = 0;    // frames the tracker reported as lost
    long long wrongSize = 0;     // frames discarded: not the camera's size
    long long duplicates = 0;    // frames discarded: delivered twice
    long long outOfOrder = 0;    // frames discarded: not after the previous one in time
    long long gaps = 0;          // frames that follow a gap in the sequence numbers
    long long lateFrames = 0;    // frames older than kLateFrameMs when they arrived
};

// The faults the loop reports, each once per occurrence.
enum class Fault {
    SourceLost,    // the source failed; cleared when it has been reopened
    CorruptFrame,  // a frame the source reported as damaged (-EBADMSG)
    WrongSize,     // a frame whose size is not the camera's
    FramesDropped, // a gap in the sequence numbers
    Renumbered,    // the sequence numbers stopped counting or started again
    Duplicate,     // a frame delivered twice
    OutOfOrder,    // a frame not after the previous one in time
    LateFrame,     // a frame that arrived long after its capture
    Diverged,      // the tracker diverged (DaemonStats::divergences)
    TrackingLost,  // the tracker reports the person lost
    Count
};
const char *faultName(Fault fault);

class Daemon {
public:
    // A fault clears after this many frames in a row without it.
    static constexpr int kFaultClearFrames = 10;
    // A frame that arrives later than this after its capture is late.
    static constexpr int kLateFrameMs = 250;
    // Divergence: the silhouette IoU falls below the tracker's loss bound
    // (TrackerConfig::lostOverlap) in one frame from at least this many
    // times that bound.
    static constexpr double kCollapseFrom = 3.0;

    // Tests: the system calls behind a `v4l2:` source (a fake device).
    // Call before setUp().
    void setDeviceOps(const hal::DeviceOps &ops) { deviceOps_ = ops; }
    // Loads the model files, opens the outputs and the source. A camera
    // that cannot be opened yet is retried by step(); a file that cannot be
    // opened is an error.
    Status setUp(const DaemonConfig &config);
    // One turn of the loop. Returns ok, −ENODATA at the end of a file
    // source (no loop) or after run.max_frames, or a fatal error.
    Status step();
    // step() until stop is set, the source ends or a fatal error.
    Status run(const volatile std::sig_atomic_t &stop);
    // Stops the source, closes the BVH (frame count patched), says
    // "not tracking" on VMC and writes the final stats line.
    Status shutDown(const char *reason);

    const DaemonStats &stats() const { return stats_; }
    const Pose &pose() const { return posture_.pose(); }
    const VmcSender &vmc() const { return vmc_; }
    const Skeleton &skeleton() const { return skeleton_; }
    bool faultActive(Fault fault) const { return faults_[static_cast<int>(fault)].active; }
    // The wait before the next reopening (0 while the source is open).
    int reopenDelayMs() const { return sourceOpen_ ? 0 : reopenDelayMs_; }

private:
    // tracker.preset is "paper": the founding paper's reference method, with
    // its tracker, its completion and no posture prior.
    bool paperPreset() const { return std::strcmp(config_.tracker.preset, "paper") == 0; }
    Status loadModel();
    void chooseCompletion(double fps);
    Status openOutputs(double fps);
    Status openSource();
    void sourceFailed(const Status &status);
    Status reopenWhenDue();
    bool acceptFrame(const hal::Frame &frame);
    void corruptFrame(const Status &status);
    Status trackFrame(const hal::Frame &frame);
    Status emitFrame(const hal::Frame &frame, long long skipped);
    bool divergence(const PostureFrame &result, char *reason, int capacity) const;
    void raiseFault(Fault fault, const char *format, ...) __attribute__((format(printf, 3, 4)));
    void clearFault(Fault fault);
    Status takeFrame();
    void endTurn(bool emitted);
    void writeStats(bool final);
    void writeEvent(const char *event, const char *key, const char *text);
    Status writeLine(const char *text, std::size_t length);
    void sleepMs(int ms);

    DaemonConfig config_;
    // Model.
    Skeleton skeleton_;
    Camera camera_;
    BodyShape shape_;
    ParameterLayout layout_;
    TrackerConfig trackerConfig_;
    EigenBasis basis_;
    bool haveBasis_ = false;
    const char *basisNote_ = nullptr;  // why there is no completion, for the start event
    CompletionOptions completion_;
    Pose initialPose_;
    double metresPerUnit_ = 0.01;

    GradientTracker tracker_;
    PostureTracker posture_;
    hal::DeviceOps deviceOps_ = hal::systemDeviceOps();
    hal::AnySource source_;
    hal::FrameOrderCheck order_;
    long long uncheckedFrames_ = 0;  // consumed since the last order check (skipped, corrupt, wrong size)
    bool emitted_ = false;           // in this turn of the loop
    bool running_ = false;  // setUp() succeeded
    bool sourceOpen_ = false;
    bool needsInitialize_ = true;
    int reopenDelayMs_ = 0;
    std::int64_t reopenAtNs_ = 0;
    long long reopenAttempts_ = 0;

    Pose lastGoodPose_;
    double lastGoodOverlap_ = 0;  // silhouette IoU of the last good frame
    PostureFrame result_;
    WorldPose world_;
    double channels_[kMaxChannels] = {};
    double reference_[kMaxChannels] = {};

    // Faults: active since its start line, and frames since it last occurred.
    struct FaultState {
        bool active = false;
        bool raised = false;  // in this turn of the loop
        long long occurrences = 0;
        long long cleanFrames = 0;
    };
    FaultState faults_[static_cast<int>(Fault::Count)];

    // Outputs.
    std::FILE *json_ = nullptr;
    bool jsonIsStdout_ = false;
    BvhWriter bvh_;
    VmcSender vmc_;
    char line_[16384] = {};

    // Statistics: totals, and the window since the last stats line.
    DaemonStats stats_;
    std::int64_t startNs_ = 0;
    std::int64_t windowStartNs_ = 0;
    long long windowFrames_ = 0;
    double windowLatencySumMs_ = 0;
    double windowLatencyMaxMs_ = 0;
    long long sourceBase_[3] = {};  // dropped, errorFrames, timeouts of sources already closed
};

}  // namespace eigentrack::firmware
