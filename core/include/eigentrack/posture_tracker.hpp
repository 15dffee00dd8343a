#pragma once
// The founding paper's full loop: the gradient tracker solves the joints the
// image shows, the posture eigenbasis completes the ones it does not.
//
// Each frame: GradientTracker::track() decides per segment whether it is
// observed and solves only the observed joints; the posture of the solved
// pose, with the unobserved joints masked, goes through PostureCompleter
// (every frame, so that the temporal and adaptive methods see the whole
// stream); the completed rotations are written back into the tracker,
// where the next frame starts from them. Without a basis the unobserved
// joints keep their last observed value (the frozen baseline).
//
// Holds the completer (a few hundred KiB, see sizeof); the tracker and the
// basis are the caller's and must outlive this object. No allocation.

#include "eigentrack/eigen_basis.hpp"
#include "eigentrack/gradient_tracker.hpp"
#include "eigentrack/posture.hpp"
#include "eigentrack/posture_completion.hpp"

namespace eigentrack {

struct PostureFrame {
    TrackResult tracking;
    // Joints whose rotation came from the completion this frame.
    bool completed[kMaxJoints] = {};
    int completedJoints = 0;
    Completion completion;  // hidden parameters and their posterior variance
};

class PostureTracker {
public:
    // basis may be nullptr (no completion, no prior). frameInterval: seconds
    // between frames (the temporal completion needs it to match the basis'
    // rate). priorWeight > 0 also puts the basis' Gaussian into the tracker's
    // normal equations (PosturePrior; shrinkage as
    // CompletionOptions::shrinkage); priorRadius > 0 makes it pull only
    // beyond that Mahalanobis distance, in units of √m (the distance a
    // training posture has on average). complete = false keeps the basis
    // for the prior alone: hidden joints keep their last value (the frozen
    // baseline, with the same tracker).
    Status configure(GradientTracker &tracker, const Skeleton &skeleton, const EigenBasis *basis,
                     const CompletionOptions &options, double frameInterval, double priorWeight = 0.0,
                     double priorRadius = 0.0, bool complete = true);
    Status initialize(const ImageView<const std::uint8_t> &frame, const Pose &initialPose);
    Status track(const ImageView<const std::uint8_t> &frame, PostureFrame &out);

    const Pose &pose() const { return tracker_->pose(); }
    bool hasBasis() const { return basis_ != nullptr; }
    // Hidden joints are completed from the basis (not only held).
    bool completes() const { return basis_ != nullptr && complete_; }
    const PostureLayout &layout() const { return layout_; }
    // The posture prior in the tracker's normal equations (weight 0: none).
    const PosturePrior &prior() const { return prior_; }

private:
    GradientTracker *tracker_ = nullptr;
    const Skeleton *skeleton_ = nullptr;
    const EigenBasis *basis_ = nullptr;
    bool complete_ = true;
    double frameInterval_ = 0.0;
    PostureLayout layout_;
    PostureCompleter completer_;
    PosturePrior prior_;
    PostureVector posture_;
    Pose completed_;
};

}  // namespace eigentrack
