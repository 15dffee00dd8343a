#pragma once
// Joint limits learnt from training motion: for every joint, a centre
// rotation and a box on the rotation vector log(centre⁻¹·R) that the
// training poses (plus a margin) fill. The tracker penalises leaving the box
// so that barely observable rotations (forearm twist, spine split) stay
// plausible.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "eigentrack/pose.hpp"

namespace eigentrack {

struct JointLimits {
    bool valid[kMaxJoints] = {};
    Eigen::Quaterniond centre[kMaxJoints];
    Eigen::Vector3d low[kMaxJoints];
    Eigen::Vector3d high[kMaxJoints];

    // Rotation vector of R relative to joint j's centre.
    Eigen::Vector3d coordinates(int j, const Eigen::Quaterniond &R) const { return logRotation(centre[j].inverse() * R); }
};

// Two passes over the training poses: addCentreSample for every pose, then
// addRangeSample for every pose, then finish().
class JointLimitsBuilder {
public:
    explicit JointLimitsBuilder(const Skeleton &skeleton) : jointCount_(skeleton.jointCount()) {}
    void addCentreSample(const Pose &pose);
    void addRangeSample(const Pose &pose);
    // margin widens every box (radians) beyond the training range.
    JointLimits finish(double margin) const;

private:
    int jointCount_;
    int samples_ = 0;
    Eigen::Vector4d quaternionSum_[kMaxJoints] = {};
    bool centred_ = false;
    JointLimits limits_;
};

}  // namespace eigentrack
