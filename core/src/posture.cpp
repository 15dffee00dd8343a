#include "eigentrack/posture.hpp"

#include <Eigen/Eigenvalues>
#include <cstring>

namespace eigentrack {

namespace {

int rotationChannelCount(const Joint &joint)
{
    int n = 0;
    for (int c = 0; c < joint.channelCount; ++c) n += isRotation(joint.channels[c]);
    return n;
}

}  // namespace

PostureMask PostureMask::all(int size)
{
    PostureMask mask;
    for (int i = 0; i < size; ++i) mask.observed[i] = true;
    return mask;
}

int PostureMask::observedCount(int size) const
{
    int n = 0;
    for (int i = 0; i < size; ++i) n += observed[i];
    return n;
}

Expected<PostureLayout> PostureLayout::create(const Skeleton &skeleton, const ParameterLayout &layout)
{
    PostureLayout posture;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        if (!layout.isFree(j) || j == layout.rootJoint()) continue;
        if (posture.jointCount_ == kMaxPostureJoints)
            return Status::error(ERANGE, "skeleton has more than kMaxPostureJoints = %d free joints below its root",
                                 kMaxPostureJoints);
        posture.joints_[posture.jointCount_] = j;
        posture.reference_[posture.jointCount_] = Eigen::Quaterniond::Identity();
        ++posture.jointCount_;
    }
    if (posture.jointCount_ == 0) return Status::error(EINVAL, "skeleton has no free joint below its root");
    return posture;
}

Expected<PostureLayout> PostureLayout::fromNames(const Skeleton &skeleton, const char *const *names, int count)
{
    if (count <= 0 || count > kMaxPostureJoints)
        return Status::error(ERANGE, "%d posture joints (1..kMaxPostureJoints = %d)", count, kMaxPostureJoints);
    PostureLayout posture;
    for (int i = 0; i < count; ++i) {
        const int j = skeleton.find(names[i]);
        if (j < 0) return Status::error(ENOENT, "skeleton has no joint '%s'", names[i]);
        if (rotationChannelCount(skeleton.joint(j)) != 3)
            return Status::error(EINVAL, "joint '%s' has %d rotation channels, not 3", names[i],
                                 rotationChannelCount(skeleton.joint(j)));
        for (int k = 0; k < i; ++k)
            if (posture.joints_[k] == j) return Status::error(EINVAL, "joint '%s' is listed twice", names[i]);
        posture.joints_[i] = j;
        posture.reference_[i] = Eigen::Quaterniond::Identity();
    }
    posture.jointCount_ = count;
    return posture;
}

int PostureLayout::offsetOf(int skeletonJoint) const
{
    for (int i = 0; i < jointCount_; ++i)
        if (joints_[i] == skeletonJoint) return 3 * i;
    return -1;
}

void PostureLayout::postureFromPose(const Pose &pose, PostureVector &x) const
{
    x.resize(size());
    for (int i = 0; i < jointCount_; ++i)
        x.segment<3>(3 * i) = logRotation(reference_[i].conjugate() * pose.rotation[joints_[i]]);
}

void PostureLayout::applyPosture(const PostureVector &x, Pose &pose) const
{
    for (int i = 0; i < jointCount_; ++i)
        pose.rotation[joints_[i]] = (reference_[i] * expRotation(x.segment<3>(3 * i))).normalized();
}

Status PostureLayout::hideJoints(const Skeleton &skeleton, const char *names, PostureMask &mask) const
{
    char name[kMaxJointNameLength];
    const char *p = names;
    while (*p) {
        const char *end = std::strchr(p, ',');
        const std::size_t length = end ? static_cast<std::size_t>(end - p) : std::strlen(p);
        if (length == 0 || length >= sizeof name)
            return Status::error(EINVAL, "bad joint name in list '%s' at offset %d", names, static_cast<int>(p - names));
        std::memcpy(name, p, length);
        name[length] = '\0';
        const int j = skeleton.find(name);
        if (j < 0) return Status::error(ENOENT, "skeleton has no joint '%s'", name);
        const int offset = offsetOf(j);
        if (offset < 0) return Status::error(EINVAL, "joint '%s' is not a posture joint (fixed, or the root)", name);
        for (int k = 0; k < 3; ++k) mask.observed[offset + k] = false;
        p += length;
        if (*p == ',') ++p;
    }
    return Status::ok();
}

void RotationMean::add(const Eigen::Quaterniond &q)
{
    const Eigen::Vector4d v = q.normalized().coeffs();
    sum_ += v * v.transpose();
    ++count_;
}

Eigen::Quaterniond RotationMean::mean() const
{
    if (count_ == 0) return Eigen::Quaterniond::Identity();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(sum_);
    const Eigen::Vector4d v = solver.eigenvectors().col(3);  // largest eigenvalue
    Eigen::Quaterniond q;
    q.coeffs() = v;
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    return q.normalized();
}

}  // namespace eigentrack
