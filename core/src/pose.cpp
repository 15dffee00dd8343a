#include "eigentrack/pose.hpp"

#include <cctype>
#include <cmath>
#include <cstring>

namespace eigentrack {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

Eigen::Quaterniond axisRotation(int axis, double angle)
{
    return Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)));
}

// Rotation channel axes of a joint in listed order; returns how many.
int rotationAxes(const Joint &joint, int axes[3])
{
    int n = 0;
    for (int c = 0; c < joint.channelCount; ++c)
        if (isRotation(joint.channels[c]) && n < 3) axes[n++] = channelAxis(joint.channels[c]);
    return n;
}

double wrapNear(double angle, double reference)
{
    return angle + 2 * kPi * std::round((reference - angle) / (2 * kPi));
}

}  // namespace

Pose Pose::rest(const Skeleton &skeleton)
{
    Pose pose;
    for (int j = 0; j < kMaxJoints; ++j) {
        pose.translation[j] = j < skeleton.jointCount() ? skeleton.joint(j).offset : Eigen::Vector3d::Zero();
        pose.rotation[j] = Eigen::Quaterniond::Identity();
    }
    return pose;
}

Expected<ParameterLayout> ParameterLayout::create(const Skeleton &skeleton, const bool *fixed)
{
    bool defaults[kMaxJoints];
    if (!fixed) {
        defaultFixedJoints(skeleton, defaults);
        fixed = defaults;
    }
    ParameterLayout layout;
    const int n = skeleton.jointCount();
    for (int j = 0; j < n; ++j) {
        layout.rotationOffset_[j] = -1;
        if (fixed[j]) continue;
        if (layout.rootJoint_ < 0) {
            layout.rootJoint_ = j;
        } else if (!skeleton.isAncestorOrSelf(layout.rootJoint_, j)) {
            return Status::error(EINVAL, "free joint '%s' is not below the pose root '%s'",
                                 skeleton.joint(j).name, skeleton.joint(layout.rootJoint_).name);
        }
    }
    if (layout.rootJoint_ < 0) return Status::error(EINVAL, "every joint is fixed: nothing to estimate");

    const Joint &root = skeleton.joint(layout.rootJoint_);
    int positionChannels = 0;
    for (int c = 0; c < root.channelCount; ++c) positionChannels += !isRotation(root.channels[c]);
    auto add = [&layout](int joint) {
        for (int k = 0; k < 3; ++k) layout.parameterJoint_[layout.count_ + k] = joint;
        layout.count_ += 3;
    };
    const int needed = 3 * (positionChannels == 3);
    int freeJoints = 0;
    for (int j = 0; j < n; ++j) freeJoints += !fixed[j];
    if (needed + 3 * freeJoints > kMaxPoseParams)
        return Status::error(ERANGE, "%d free joints need %d pose parameters (kMaxPoseParams = %d)", freeJoints,
                             needed + 3 * freeJoints, kMaxPoseParams);
    if (positionChannels == 3) {
        layout.translationOffset_ = 0;
        add(layout.rootJoint_);
    }
    for (int j = 0; j < n; ++j) {
        if (fixed[j]) continue;
        layout.rotationOffset_[j] = layout.count_;
        add(j);
    }
    return layout;
}

void defaultFixedJoints(const Skeleton &skeleton, bool *fixed)
{
    const int n = skeleton.jointCount();
    for (int j = 0; j < n; ++j) {
        const Joint &joint = skeleton.joint(j);
        int axes[3];
        fixed[j] = rotationAxes(joint, axes) < 3 || nameContains(joint.name, "finger") ||
                   nameContains(joint.name, "thumb") || nameContains(joint.name, "toe");
    }
    // An extra root above the real one: its only child carries the position.
    if (n > 1 && skeleton.childCount(0) == 1) {
        const Joint &child = skeleton.joint(1);
        int positions = 0;
        for (int c = 0; c < child.channelCount; ++c) positions += !isRotation(child.channels[c]);
        if (child.parent == 0 && positions == 3) fixed[0] = true;
    }
}

Status markFixedJoints(const Skeleton &skeleton, const char *names, bool *fixed)
{
    if (!names) return Status::ok();
    char name[kMaxJointNameLength];
    const char *p = names;
    while (*p) {
        const char *end = std::strchr(p, ',');
        const std::size_t len = end ? static_cast<std::size_t>(end - p) : std::strlen(p);
        if (len >= sizeof(name))
            return Status::error(ERANGE, "joint name '%.*s' longer than kMaxJointNameLength = %d",
                                 static_cast<int>(len), p, kMaxJointNameLength);
        std::memcpy(name, p, len);
        name[len] = '\0';
        if (len > 0) {
            const int j = skeleton.find(name);
            if (j < 0) return Status::error(EINVAL, "unknown joint '%s' in the fixed-joint list", name);
            fixed[j] = true;
        }
        p += len + (end ? 1 : 0);
    }
    return Status::ok();
}

Eigen::Quaterniond eulerToRotation(const int axes[3], const Eigen::Vector3d &angles)
{
    return axisRotation(axes[0], angles[0]) * axisRotation(axes[1], angles[1]) * axisRotation(axes[2], angles[2]);
}

Eigen::Vector3d rotationToEuler(const int axes[3], const Eigen::Quaterniond &q, const Eigen::Vector3d &reference)
{
    // R = R_i(a)·R_j(b)·R_k(c) for distinct axes i, j, k; s = +1 when
    // (i, j, k) is a cyclic permutation of (x, y, z).
    const int i = axes[0], j = axes[1], k = axes[2];
    const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
    const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
    const double sb = std::fmax(-1.0, std::fmin(1.0, s * R(i, k)));
    const double cb = std::sqrt(std::fmax(0.0, 1.0 - sb * sb));

    Eigen::Vector3d first, second;
    if (cb > 1e-12) {
        first = {std::atan2(-s * R(j, k), R(k, k)), std::asin(sb), std::atan2(-s * R(i, j), R(i, i))};
        second = {first[0] + kPi, kPi - first[1], first[2] + kPi};
    } else {
        // Gimbal lock: only a combination of a and c is determined. Keep a
        // at the reference and take c from R_k(c) = R_j(b)ᵀ·R_i(a)ᵀ·R.
        const double a = reference[0], b = std::asin(sb);
        const Eigen::Matrix3d Rk =
            (axisRotation(j, b).inverse() * axisRotation(i, a).inverse() * q.normalized()).toRotationMatrix();
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        first = {a, b, std::atan2(Rk(k2, k1), Rk(k1, k1))};
        second = first;
    }
    double bestCost = 0;
    Eigen::Vector3d best;
    for (int branch = 0; branch < 2; ++branch) {
        Eigen::Vector3d e = branch ? second : first;
        for (int a = 0; a < 3; ++a) e[a] = wrapNear(e[a], reference[a]);
        const double cost = (e - reference).cwiseAbs().sum();
        if (branch == 0 || cost < bestCost) {
            bestCost = cost;
            best = e;
        }
    }
    return best;
}

void poseFromChannels(const Skeleton &skeleton, const double *channels, Pose &pose)
{
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const Joint &joint = skeleton.joint(j);
        const double *v = channels + joint.firstChannel;
        Eigen::Vector3d t = joint.offset;
        Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
        for (int c = 0; c < joint.channelCount; ++c) {
            const int axis = channelAxis(joint.channels[c]);
            if (isRotation(joint.channels[c])) q = q * axisRotation(axis, v[c] * kDegToRad);
            else t[axis] = v[c];
        }
        pose.translation[j] = t;
        pose.rotation[j] = q.normalized();
    }
}

void channelsFromPose(const Skeleton &skeleton, const Pose &pose, const double *reference, double *channels)
{
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const Joint &joint = skeleton.joint(j);
        double *out = channels + joint.firstChannel;
        int axes[3];
        const int rotations = rotationAxes(joint, axes);
        Eigen::Vector3d euler = Eigen::Vector3d::Zero();
        if (rotations == 3) {
            Eigen::Vector3d ref = Eigen::Vector3d::Zero();
            if (reference) {
                int r = 0;
                for (int c = 0; c < joint.channelCount; ++c)
                    if (isRotation(joint.channels[c])) ref[r++] = reference[joint.firstChannel + c] * kDegToRad;
            }
            euler = rotationToEuler(axes, pose.rotation[j], ref) / kDegToRad;
        } else if (rotations > 0) {
            // Fewer than three rotation channels: such joints are fixed, so
            // their values come from the reference (or are zero).
            int r = 0;
            for (int c = 0; c < joint.channelCount; ++c)
                if (isRotation(joint.channels[c])) euler[r++] = reference ? reference[joint.firstChannel + c] : 0.0;
        }
        int r = 0;
        for (int c = 0; c < joint.channelCount; ++c) {
            if (isRotation(joint.channels[c])) out[c] = euler[r++];
            else out[c] = pose.translation[j][channelAxis(joint.channels[c])];
        }
    }
}

void applyIncrement(const ParameterLayout &layout, const PoseVector &delta, Pose &pose)
{
    const int root = layout.rootJoint();
    if (layout.translationOffset() >= 0) pose.translation[root] += delta.segment<3>(layout.translationOffset());
    for (int p = 0; p < layout.count(); p += 3) {
        const int j = layout.jointOfParameter(p);
        if (p == layout.translationOffset()) continue;
        pose.rotation[j] = (pose.rotation[j] * expRotation(delta.segment<3>(p))).normalized();
    }
}

Eigen::Quaterniond expRotation(const Eigen::Vector3d &omega)
{
    const double angle = omega.norm();
    if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * omega.x(), 0.5 * omega.y(), 0.5 * omega.z()).normalized();
    return Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle));
}

Eigen::Vector3d logRotation(const Eigen::Quaterniond &qIn)
{
    Eigen::Quaterniond q = qIn.normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const Eigen::Vector3d v = q.vec();
    const double s = v.norm();
    if (s < 1e-12) return 2.0 * v;
    return 2.0 * std::atan2(s, q.w()) * v / s;
}

}  // namespace eigentrack
