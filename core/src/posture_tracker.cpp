#include "eigentrack/posture_tracker.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace eigentrack {

Status PostureTracker::configure(GradientTracker &tracker, const Skeleton &skeleton, const EigenBasis *basis,
                                 const CompletionOptions &options, double frameInterval, double priorWeight,
                                 double priorRadius, bool complete)
{
    if (!(frameInterval > 0.0) || !std::isfinite(frameInterval))
        return Status::error(EINVAL, "frame interval %g s is not positive", frameInterval);
    if (!(priorWeight >= 0.0) || !std::isfinite(priorWeight) || !(priorRadius >= 0.0) || !std::isfinite(priorRadius))
        return Status::error(EINVAL, "posture prior weight %g and radius %g must be finite and not negative", priorWeight,
                             priorRadius);
    tracker_ = &tracker;
    skeleton_ = &skeleton;
    basis_ = basis;
    complete_ = complete;
    frameInterval_ = frameInterval;
    tracker.setPosturePrior(nullptr);
    if (!basis) return Status::ok();
    Expected<PostureLayout> layout = basis->layoutFor(skeleton);
    ET_TRY(layout.status());
    layout_ = *layout;
    // Basis joints the tracker keeps fixed count as observed: their value
    // (the initial pose's) is known.
    if (complete && options.method == CompletionMethod::Temporal) {
        const double steps = basis->frameRate() * frameInterval;
        if (std::fabs(steps - std::round(steps)) > 0.1 || std::round(steps) < 1)
            return Status::error(EINVAL,
                                 "the basis models motion at %g frames/s; frames every %g s are not a whole number "
                                 "of its steps (train it at this rate, or use a per-frame method)",
                                 basis->frameRate(), frameInterval);
    }
    if (complete) ET_TRY(completer_.configure(*basis, options));
    if (priorWeight > 0.0) {
        prior_.layout = layout_;
        prior_.mean = basis->mean();
        PostureMatrix &s = prior_.precision;
        basis->covariance(s);
        // Shrunk towards its diagonal and floored, so that directions the
        // training never moved in are discouraged, not forbidden.
        const PostureVector diagonal = s.diagonal();
        s *= 1.0 - options.shrinkage;
        s.diagonal() += options.shrinkage * diagonal;
        s.diagonal().array() += 1e-3 * diagonal.mean();
        const PostureMatrix covariance = s;
        s = covariance.llt().solve(PostureMatrix::Identity(layout_.size(), layout_.size()));
        if (!s.allFinite()) return Status::error(EDOM, "the basis covariance cannot be inverted for the posture prior");
        prior_.weight = priorWeight;
        prior_.radius = priorRadius * std::sqrt(double(layout_.size()));
        tracker.setPosturePrior(&prior_);
    }
    return Status::ok();
}

Status PostureTracker::initialize(const ImageView<const std::uint8_t> &frame, const Pose &initialPose)
{
    if (!tracker_) return Status::error(EINVAL, "posture tracker used before configure()");
    ET_TRY(tracker_->initialize(frame, initialPose));
    if (!completes()) return Status::ok();
    completer_.reset();
    layout_.postureFromPose(initialPose, posture_);
    Expected<Completion> first = completer_.complete(posture_, PostureMask::all(layout_.size()), 0.0);
    return first.status();
}

Status PostureTracker::track(const ImageView<const std::uint8_t> &frame, PostureFrame &out)
{
    if (!tracker_) return Status::error(EINVAL, "posture tracker used before configure()");
    out = PostureFrame();
    ET_TRY(tracker_->track(frame, out.tracking));
    for (int j = 0; j < skeleton_->jointCount(); ++j) {
        out.completed[j] = !out.tracking.jointObserved[j] && tracker_->layout().isFree(j) &&
                           j != tracker_->layout().rootJoint();
        out.completedJoints += out.completed[j];
    }
    if (!completes()) return Status::ok();

    layout_.postureFromPose(tracker_->pose(), posture_);
    PostureMask mask = PostureMask::all(layout_.size());
    for (int i = 0; i < layout_.jointCount(); ++i)
        if (out.completed[layout_.joint(i)])
            for (int k = 0; k < 3; ++k) mask.observed[3 * i + k] = false;
    Expected<Completion> completion = completer_.complete(posture_, mask, frameInterval_);
    if (!completion) {
        // A failed completion must not stop tracking: the hidden joints keep
        // their last value, and the caller sees why.
        completer_.reset();
        return completion.status();
    }
    out.completion = *completion;
    if (completion->hidden == 0) return Status::ok();
    completed_ = tracker_->pose();
    layout_.applyPosture(posture_, completed_);
    tracker_->setHiddenRotations(completed_);
    return Status::ok();
}

}  // namespace eigentrack
