#pragma once
// Forward kinematics of the articulated body and the Jacobian of any
// body-fixed point with respect to the pose parameters.

#include <Eigen/Core>

#include "eigentrack/pose.hpp"

namespace eigentrack {

// Rigid transform x ↦ R·x + t.
struct RigidTransform {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();

    Eigen::Vector3d apply(const Eigen::Vector3d &x) const { return R * x + t; }
    Eigen::Vector3d applyInverse(const Eigen::Vector3d &y) const { return R.transpose() * (y - t); }
    RigidTransform operator*(const RigidTransform &o) const { return {R * o.R, R * o.t + t}; }
};

// For every joint, its frame (after its own rotation) in world coordinates.
struct WorldPose {
    RigidTransform joint[kMaxJoints];
};

void forwardKinematics(const Skeleton &skeleton, const Pose &pose, WorldPose &world);

using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxPoseParams>;

// d p_world / d θ for a point rigidly attached to `joint`, at world position
// pWorld, under the increments of pose.hpp. J is resized to 3 × layout.count().
void pointJacobian(const Skeleton &skeleton, const ParameterLayout &layout, const WorldPose &world,
                   int joint, const Eigen::Vector3d &pWorld, PointJacobian &J);

}  // namespace eigentrack
