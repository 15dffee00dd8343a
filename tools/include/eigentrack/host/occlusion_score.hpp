#pragma once
// Scoring tracking through occlusion against a sequence's occlusion.json
// (docs/evaluation.md, "Occlusion"): the error of the joints while they are
// hidden and of the others, how long a joint takes to come back within a
// tolerance once it shows again, and how well the tracker's per-frame
// decision (its log's "observed" list) agrees with the truth.

#include <string>
#include <vector>

#include "eigentrack/host/evaluation.hpp"
#include "eigentrack/host/occlusion.hpp"

namespace eigentrack::host {

struct OcclusionScoreOptions {
    // Reasons that count as hidden ("self", "occluder", "out-of-frame");
    // empty: all three.
    std::vector<std::string> reasons;
    double reacquiredMm = 30;  // back within this error after reappearing
};

struct OcclusionScore {
    int hiddenPairs = 0;        // (frame, scored point) pairs whose joint is hidden
    double hiddenMpjpeMm = 0;   // mean error over them (0 when there are none)
    int visiblePairs = 0;
    double visibleMpjpeMm = 0;  // mean error over every other pair
    // The same with the tracked root moved onto the true one
    // (FrameErrors::rootAlignedMm): what completion can change.
    double hiddenRootAlignedMm = 0;
    double visibleRootAlignedMm = 0;
    // Reacquisition, per episode: a scored joint hidden for one or more
    // frames in a row that shows again before the last frame.
    int episodes = 0;
    int reacquired = 0;               // episodes whose joint came back within reacquiredMm
    double meanReacquireSeconds = 0;  // over the reacquired episodes
    double maxReacquireSeconds = 0;
};

// evaluation must have been made with the truth's frames from 0 (its
// FrameErrors::frame indexes occlusion). A point is hidden in a frame when
// its joint is (an End Site follows its joint).
OcclusionScore scoreOcclusion(const Evaluation &evaluation, const OcclusionTruth &occlusion,
                              const OcclusionScoreOptions &options);

// The tracker's decisions from a `track --log` file: per frame, the joints
// it solved from the image ("observed") and those it did not ("completed",
// or "frozen" without a basis). Throws std::runtime_error naming the file
// and line for a line that is not such an object or names an unknown joint.
struct TrackerDecisions {
    std::vector<std::vector<int>> observed, hidden;  // per log line, in frame order
};
TrackerDecisions loadTrackerDecisions(const std::string &path, const Skeleton &skeleton);

struct DecisionAgreement {
    int pairs = 0;          // (frame, joint) pairs the tracker decided on
    int agreeing = 0;
    int truthHidden = 0;    // of the pairs, hidden in the truth
    int judgedHidden = 0;   // of those, also judged hidden by the tracker
    int truthVisible = 0;
    int judgedVisible = 0;  // of those, also judged observed
    // Where the disagreements are: per joint (skeleton index), the pairs
    // judged hidden while visible and judged observed while hidden, and the
    // latter by the reason the truth gives for the joint itself.
    std::vector<int> falseHidden, falseObserved;
    int falseObservedSelf = 0, falseObservedOccluder = 0, falseObservedOutOfFrame = 0;
    double agreement() const { return pairs ? static_cast<double>(agreeing) / pairs : 0; }
};

// Over the joints that have capsules (occlusion.json judges only those).
// The tracker leaves a joint to the completion only when nothing at or
// below it shows (docs/tracker.md), so a joint counts as hidden in the
// truth when it and every joint with capsules below it are hidden.
// Frame 0 (the initialisation, decided by nobody) is left out.
DecisionAgreement compareDecisions(const TrackerDecisions &decisions, const OcclusionTruth &occlusion,
                                   const Skeleton &skeleton, const BodyShape &shape,
                                   const OcclusionScoreOptions &options);

}  // namespace eigentrack::host
