#include "eigentrack/joint_limits.hpp"

namespace eigentrack {

void JointLimitsBuilder::addCentreSample(const Pose &pose)
{
    for (int j = 0; j < jointCount_; ++j) {
        Eigen::Vector4d q = pose.rotation[j].coeffs();
        // q and −q are the same rotation: sum in one hemisphere.
        if (samples_ > 0 && q.dot(quaternionSum_[j]) < 0) q = -q;
        quaternionSum_[j] += q;
    }
    ++samples_;
}

void JointLimitsBuilder::addRangeSample(const Pose &pose)
{
    if (!centred_) {
        for (int j = 0; j < jointCount_; ++j) {
            Eigen::Quaterniond c;
            c.coeffs() = quaternionSum_[j];
            limits_.centre[j] = quaternionSum_[j].norm() > 1e-12 ? c.normalized() : Eigen::Quaterniond::Identity();
            limits_.low[j] = Eigen::Vector3d::Constant(1e9);
            limits_.high[j] = Eigen::Vector3d::Constant(-1e9);
        }
        centred_ = true;
    }
    for (int j = 0; j < jointCount_; ++j) {
        const Eigen::Vector3d x = limits_.coordinates(j, pose.rotation[j]);
        limits_.low[j] = limits_.low[j].cwiseMin(x);
        limits_.high[j] = limits_.high[j].cwiseMax(x);
        limits_.valid[j] = true;
    }
}

JointLimits JointLimitsBuilder::finish(double margin) const
{
    JointLimits out = limits_;
    for (int j = 0; j < jointCount_; ++j) {
        if (!out.valid[j]) continue;
        out.low[j].array() -= margin;
        out.high[j].array() += margin;
    }
    return out;
}

}  // namespace eigentrack
