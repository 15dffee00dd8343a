#pragma once
// Posture data on the host: motion files turned into the core's posture
// vectors for training (`eigentrack train`, docs/training.md), training
// statistics kept in shards that merge, and whole motions completed by the
// core's PostureCompleter (`eigentrack complete`). The algorithms are the
// core's (PostureLayout, RotationMean, PostureStatistics, EigenBasis,
// PostureCompleter); this is the file and clip handling around them.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "eigentrack/eigen_basis.hpp"
#include "eigentrack/host/mirror.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/posture.hpp"
#include "eigentrack/posture_completion.hpp"
#include "eigentrack/posture_statistics.hpp"

namespace eigentrack::host {

// A split list (data/split/*.txt): one BVH file name per line, resolved
// against dataDir unless absolute; '#' starts a comment, blank lines are
// skipped. Throws naming the list and the line of a file that does not
// exist, or of a name listed twice.
std::vector<std::string> readSplitList(const std::string &listPath, const std::string &dataDir);

// The BVH files of --in arguments: a file as given, a folder as every *.bvh
// below it, sorted (listBvhFiles). Throws for a missing path, an empty
// folder or a file named twice.
std::vector<std::string> expandBvhInputs(const std::vector<std::string> &inputs);

struct TrainingProgress {
    int pass = 1;        // 1: average rotations, 2: statistics
    int filesDone = 0;
    int fileCount = 0;
    long frames = 0;     // frames read in this pass so far (mirrored copies not counted)
};

struct TrainingOptions {
    // Resample every clip to this rate (frames/s) first; 0 keeps the clips'
    // own rate, which must then be the same in every file.
    double rate = 0.0;
    // Also train on the left/right mirror image of every clip (mirror.hpp).
    bool mirror = false;
    double mirrorTolerance = kDefaultMirrorTolerance;
    // Joints fixed in addition to defaultFixedJoints (comma-separated).
    std::string fixedJoints;
    // Take the posture relative to these rotations, one per posture joint
    // in layout order, named (a shard's or a basis' references) instead of
    // the corpus' own average rotations; pass 1 is then skipped. This is
    // what makes the statistics of separate shards mergeable.
    std::vector<std::string> referenceJoints;
    std::vector<Eigen::Quaterniond> references;
    std::function<void(const TrainingProgress &)> progress;  // after every file
};

// What training accumulates over a corpus, or over one shard of it.
struct PostureShard {
    // The clips' hierarchy: joint names, parents and End Sites (a shard read
    // from a file keeps only these, with three rotation channels for every
    // posture joint).
    Skeleton skeleton;
    std::vector<std::string> jointNames;  // the posture joints, in layout order
    std::vector<Eigen::Quaterniond> references;
    PostureStatistics statistics;
    std::uint64_t frames = 0;   // training frames, mirrored copies included
    std::uint32_t files = 0;    // clip files read
    bool mirrored = false;
    std::vector<std::string> inputs;  // the files, in order
};

// Pass 1: the average rotation of every posture joint (RotationMean), set
// as the layout's references (unless options give them); pass 2: the
// PostureStatistics of the posture vectors, one clip after the other
// (endClip between clips, and between a clip and its mirror image). Every
// file must have the first file's hierarchy (names, parents, End Sites);
// throws std::runtime_error naming the file that differs, or whose rate
// differs, or a file that does not load.
std::unique_ptr<PostureShard> accumulatePostureData(const std::vector<std::string> &files,
                                                    const TrainingOptions &options);

// Adds `other` (read from `otherName`) to `into`. Throws naming otherName
// unless both have the same hierarchy, posture joints, references, rate and
// mirroring.
void mergePostureShards(PostureShard &into, const PostureShard &other, const std::string &otherName);

// The .ets shard file (docs/training.md#shard-files). Throws
// std::runtime_error naming the file (and the byte offset when it is
// malformed, truncated or fails its CRC32).
void writePostureShard(const std::string &path, const PostureShard &shard);
std::unique_ptr<PostureShard> readPostureShard(const std::string &path);

// The posture joints' names and references of an .ets shard or an .etb
// basis, for TrainingOptions::references.
void readReferences(const std::string &path, std::vector<std::string> &joints,
                    std::vector<Eigen::Quaterniond> &references);

// EigenBasis::build over the accumulated statistics. Throws with the core's
// message.
void buildBasis(const PostureShard &shard, const BasisOptions &options, const std::string &provenanceText,
                EigenBasis &out);

// Joints of the layout whose rotation never changes in the statistics
// (zero variance): worth fixing, since the basis can say nothing of them.
std::vector<std::string> motionlessJoints(const PostureShard &shard);

// The spectrum as a table: component, eigenvalue, share of the total and
// cumulative share, for the first `rows` components (0: all), l marked.
void writeSpectrumTable(std::ostream &out, const EigenBasis &basis, int rows = 0);
// The spectrum as a PNG through gnuplot: each component's share of the
// variance and the cumulative contribution ratio, in percent.
void plotSpectrum(const std::string &pngPath, const EigenBasis &basis, const std::string &title);

// `--hide J1,J2@A-B`: joints hidden over frames A..B inclusive (from 0).
struct HiddenSpan {
    std::string joints;  // comma-separated BVH names
    int first = 0;
    int last = 0;
};
// Throws std::runtime_error quoting the spec when it is malformed.
HiddenSpan parseHiddenSpan(const std::string &spec);

struct MotionCompletionSummary {
    int completedFrames = 0;       // frames with at least one hidden parameter
    long completedParameters = 0;  // hidden parameters filled in, over all frames
    double meanVariance = 0.0;     // mean of the core's posterior variance over those frames (rad²)
};

// The motion with the spans' joints completed: every frame, in order, goes
// through one PostureCompleter (temporal state carries from frame to frame)
// with the spans' joints masked. The hidden joints' input values never reach
// the core (they are overwritten with NaN first), and their channels in the
// result come from the estimate alone: rotations from the completion,
// positions from the joint's OFFSET. Every other channel is copied. The
// temporal method needs the motion at the basis' rate or a whole fraction
// of it; throws naming `name` otherwise, for a joint that is not a posture
// joint of the basis, or for a span outside the motion.
Motion completeMotion(const Motion &motion, const std::string &name, const EigenBasis &basis,
                      const std::vector<HiddenSpan> &spans, const CompletionOptions &options,
                      MotionCompletionSummary *summary = nullptr);

}  // namespace eigentrack::host
