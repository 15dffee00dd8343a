#pragma once
// eigentrackd's configuration: one JSON file (docs/firmware.md has every
// key) whose values the command line may override with --set key=value,
// keys written as dotted paths ("capture.fps", "output.bvh"). Every key has
// a default except the source, the camera and the skeleton. Unknown keys,
// values of the wrong type or out of range are errors that name the file,
// line and column (or the --set argument).

#include "eigentrack/status.hpp"
#include "eigentrack/tracking_setup.hpp"

namespace eigentrack::firmware {

// String values, in bytes with the terminating NUL: paths and the source,
// the VMC host, a completion method, a tracker preset. Longer values are
// ERANGE errors naming the capacity.
inline constexpr int kMaxConfigString = 256;
inline constexpr int kMaxConfigHost = 64;
inline constexpr int kMaxConfigMethod = 32;
inline constexpr int kMaxConfigPreset = 16;

struct DaemonConfig {
    char source[kMaxConfigString] = {};  // v4l2:/dev/video0 | libcamera:0 | file:clip.y4m
    struct Capture {
        int width = 320;
        int height = 240;
        double fps = 30.0;
        bool paced = true;   // file: at the file's rate
        bool loop = false;   // file: start again at the end
        int frameTimeoutMs = 1000;
    } capture;
    struct Model {
        char camera[kMaxConfigString] = {};
        char skeleton[kMaxConfigString] = {};
        int initFrame = 0;
        char shape[kMaxConfigString] = {};  // "": capsules from the bone lengths
        char basis[kMaxConfigString] = "builtin";  // "builtin", a .etb file, or "": no completion
        char completion[kMaxConfigMethod] = {};  // "": temporal (paper with tracker.preset paper)
        bool adaptive = false;
        double shrinkage = 0.0;
        // The posture prior (PostureTracker); the paper preset turns it off.
        double priorWeight = kDefaultPriorWeight;
        double priorRadius = kDefaultPriorRadius;  // in units of sqrt(m); 0: the prior pulls everywhere
    } model;
    struct Tracker {
        char preset[kMaxConfigPreset] = "default";  // default | paper
        int features = 0;             // 0: the preset's
        int levels = 0;
        char fixed[kMaxConfigString] = {};  // comma-separated joints kept at the initial pose
        bool recoverOnLoss = true;
        double bandPass = 0.0;  // TrackerConfig::bandPass: 1 for a scene whose light changes
        double balanceWeight = -1.0;  // TrackerConfig::balanceWeight; −1: the preset's (0)
        int reacquireInterval = -1;   // TrackerConfig::reacquireInterval; −1: the preset's (5; paper 0)
        int reacquirePeriod = -1;     // TrackerConfig::reacquirePeriod; −1: the preset's (10; paper 0)
    } tracker;
    struct Output {
        char json[kMaxConfigString] = "-";  // "-": standard output; "": none
        bool jsonPose = true;               // BVH channels in each frame's line
        char bvh[kMaxConfigString] = {};    // "": no recording
        int bvhFlushFrames = 30;
        char vmcHost[kMaxConfigHost] = "127.0.0.1";
        int vmcPort = 39539;                // 0: no VMC stream
        double statsSeconds = 5.0;
    } output;
    struct Faults {
        int reopenMinMs = 100;
        int reopenMaxMs = 5000;
        double maxResidualGrey = 60.0;  // brightness residual scale beyond which the tracker has diverged
        double maxRootStepM = 0.5;      // root movement per frame beyond which it has diverged
    } faults;
    long long maxFrames = 0;  // run.max_frames: stop after this many frames (0: never)
};

// Reads the file into config (keys absent from the file keep their value).
Status loadConfigFile(const char *path, DaemonConfig &config);
// "key=value" from the command line; value as in JSON without quotes for
// strings ("output.bvh=/var/lib/eigentrack/take.bvh", "capture.loop=true").
Status applyOverride(const char *assignment, DaemonConfig &config);
// Fails naming the first missing required key.
Status checkConfig(const DaemonConfig &config);
// The whole configuration as a JSON document (the --print-config output).
Status formatConfig(const DaemonConfig &config, char *buffer, int capacity);

}  // namespace eigentrack::firmware
