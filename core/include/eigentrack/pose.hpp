#pragma once
// The pose of an articulated body and the parameters the solver moves.
//
// A Pose holds, for every joint, its local translation (the BVH position
// channels, or the OFFSET when it has none) and its local rotation as a unit
// quaternion (the BVH rotation channels composed in the listed order). This
// representation has no gimbal lock; Euler angles exist only at the BVH
// boundary.
//
// The solver's parameter vector θ (see ParameterLayout) is an increment
// around the current pose:
//   [ Δt_root (3, in the root's parent frame) | ω_root (3) | ω_j (3) for each free joint ]
// applied as t_root += Δt and R_j ← R_j · exp([ω_j]×) (a rotation about the
// joint's own, already rotated, axes). Fixed joints keep the values of the
// pose they were given (usually the initial pose).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "eigentrack/capacity.hpp"
#include "eigentrack/skeleton.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

struct Pose {
    Eigen::Vector3d translation[kMaxJoints];
    Eigen::Quaterniond rotation[kMaxJoints];

    // The rest pose: translations are the OFFSETs, rotations identity.
    static Pose rest(const Skeleton &skeleton);
};

using PoseVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxPoseParams, 1>;

// Which joints the solver may rotate, and where each one's parameters sit.
class ParameterLayout {
public:
    // fixed[i] marks joint i as fixed; nullptr uses defaultFixedJoints().
    // Fails when the free joints need more than kMaxPoseParams parameters or
    // when the free joints do not form one tree under a single root.
    static Expected<ParameterLayout> create(const Skeleton &skeleton, const bool *fixed = nullptr);

    int count() const { return count_; }
    // The topmost free joint: its translation and rotation are free.
    int rootJoint() const { return rootJoint_; }
    // Index of the first of the root's 3 translation parameters, or -1 when
    // the root has no position channels (its translation is then fixed).
    int translationOffset() const { return translationOffset_; }
    // Index of the first of joint j's 3 rotation parameters, or -1 if fixed.
    int rotationOffset(int joint) const { return rotationOffset_[joint]; }
    bool isFree(int joint) const { return rotationOffset_[joint] >= 0; }
    // The joint a parameter belongs to.
    int jointOfParameter(int p) const { return parameterJoint_[p]; }

private:
    int count_ = 0;
    int rootJoint_ = -1;
    int translationOffset_ = -1;
    int rotationOffset_[kMaxJoints] = {};
    int parameterJoint_[kMaxPoseParams] = {};
};

// The documented default set of fixed joints (docs/pose.md): joints with
// fewer than three rotation channels; fingers, thumbs and toes (by name);
// and an extra root above the real one (a root whose only child has
// position channels, like Bandai's joint_Root). Joints that a data set
// never moves (CMU's LHipJoint/RHipJoint) are best fixed by name with
// markFixedJoints. fixed must hold skeleton.jointCount() entries.
void defaultFixedJoints(const Skeleton &skeleton, bool *fixed);

// Marks, in addition, the joints named in a comma-separated list. Fails
// naming the first unknown joint.
Status markFixedJoints(const Skeleton &skeleton, const char *commaSeparatedNames, bool *fixed);

// BVH channel values (one MOTION frame, degrees and skeleton units) to a pose.
void poseFromChannels(const Skeleton &skeleton, const double *channels, Pose &pose);

// A pose to BVH channel values. For each joint the Euler triple nearest to
// `reference` (for example the previous frame, or the frame the pose came
// from) is chosen among the equivalent ones, so that a round trip returns
// the same numbers and written motion does not jump by 360°. reference may be
// nullptr (angles in (-180, 180]).
void channelsFromPose(const Skeleton &skeleton, const Pose &pose, const double *reference, double *channels);

// t_root += Δt; R_j ← R_j · exp(ω_j) for every free joint.
void applyIncrement(const ParameterLayout &layout, const PoseVector &delta, Pose &pose);

// The rotation exp([ω]×) and its inverse (angle in [0, π]).
Eigen::Quaterniond expRotation(const Eigen::Vector3d &omega);
Eigen::Vector3d logRotation(const Eigen::Quaterniond &q);

// Euler angles (radians) for rotation channels composed in the order given
// by axes[0..2] (0 = X, 1 = Y, 2 = Z): R = R_a0(e0)·R_a1(e1)·R_a2(e2).
Eigen::Quaterniond eulerToRotation(const int axes[3], const Eigen::Vector3d &angles);
// The decomposition nearest to `reference` among the equivalent triples.
Eigen::Vector3d rotationToEuler(const int axes[3], const Eigen::Quaterniond &q, const Eigen::Vector3d &reference);

}  // namespace eigentrack
