#pragma once
// The posture vector: what the eigenbasis models and what completion fills.
//
// It holds the rotations of the articulated joints below the root (the
// root's position and orientation say where the person is, not how they
// stand), 3 parameters per joint, in the order of PostureLayout:
//   x_j = log(Rref_j⁻¹ · R_j)
// R_j is the joint's local rotation (Pose::rotation) and Rref_j a reference
// rotation learnt with the basis (the average rotation of that joint in the
// training data). Measuring from the average rather than from the BVH rest
// keeps every training frame far from the log map's cut at 180°, so the
// vector is continuous (Euler angles, and even rotations from the rest of
// skeletons whose rest is not a natural posture, wrap).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "eigentrack/capacity.hpp"
#include "eigentrack/pose.hpp"
#include "eigentrack/skeleton.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

using PostureVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxPostureParams, 1>;
using PostureMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxPostureParams, kMaxPostureParams>;

// One flag per posture parameter: true where the value is observed.
struct PostureMask {
    bool observed[kMaxPostureParams] = {};

    static PostureMask all(int size);
    int observedCount(int size) const;
};

class PostureLayout {
public:
    // The posture joints of a skeleton: the tracker's free joints (layout)
    // other than its root, in skeleton order. References start at identity.
    static Expected<PostureLayout> create(const Skeleton &skeleton, const ParameterLayout &layout);
    // The joints named, in that order (as a basis file lists them). Fails
    // naming the first joint the skeleton does not have, or one that has
    // fewer than three rotation channels.
    static Expected<PostureLayout> fromNames(const Skeleton &skeleton, const char *const *names, int count);

    int jointCount() const { return jointCount_; }
    int size() const { return 3 * jointCount_; }
    int joint(int i) const { return joints_[i]; }
    // Posture index of skeleton joint j's first parameter, or -1.
    int offsetOf(int skeletonJoint) const;

    const Eigen::Quaterniond &reference(int i) const { return reference_[i]; }
    void setReference(int i, const Eigen::Quaterniond &q) { reference_[i] = q.normalized(); }

    void postureFromPose(const Pose &pose, PostureVector &x) const;
    // Writes the posture joints' rotations; every other joint is untouched.
    void applyPosture(const PostureVector &x, Pose &pose) const;

    // Marks the parameters of the named joints (comma-separated BVH names)
    // hidden in `mask`. Fails naming a joint that is not in the layout.
    Status hideJoints(const Skeleton &skeleton, const char *commaSeparatedNames, PostureMask &mask) const;

private:
    int jointCount_ = 0;
    int joints_[kMaxPostureJoints] = {};
    Eigen::Quaterniond reference_[kMaxPostureJoints];
};

// Averages unit quaternions (Markley et al. 2007): the principal
// eigenvector of Σ q·qᵀ, which does not care about the sign of each q and
// whose sums merge across shards by addition.
class RotationMean {
public:
    void add(const Eigen::Quaterniond &q);
    void merge(const RotationMean &other) { sum_ += other.sum_; count_ += other.count_; }
    long count() const { return count_; }
    Eigen::Quaterniond mean() const;  // identity when empty

private:
    Eigen::Matrix4d sum_ = Eigen::Matrix4d::Zero();
    long count_ = 0;
};

}  // namespace eigentrack
