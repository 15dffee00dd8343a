#include "eigentrack/host/pose_offset.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace eigentrack::host {

void applyPoseOffset(const Skeleton &skeleton, const ParameterLayout &layout, const PoseOffset &offset, Pose &current,
                     Pose &previous)
{
    // From the raw mt19937 sequence, which every standard library gives
    // alike (its distributions differ): z uniform in [-1, 1] and a uniform
    // azimuth make a direction uniform on the sphere.
    std::mt19937 random(offset.seed);
    const auto uniform = [&] { return static_cast<double>(random()) / 4294967296.0; };
    const auto direction = [&] {
        const double z = 2 * uniform() - 1, azimuth = 2 * M_PI * uniform();
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        return Eigen::Vector3d(r * std::cos(azimuth), r * std::sin(azimuth), z);
    };
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        if (layout.rotationOffset(j) < 0) continue;
        const Eigen::Quaterniond turn(Eigen::AngleAxisd(offset.rotationRad, direction()));
        current.rotation[j] = current.rotation[j] * turn;
        previous.rotation[j] = previous.rotation[j] * turn;
    }
    const int root = layout.rootJoint();
    const Eigen::Vector3d shift = direction() * offset.rootTranslation;
    current.translation[root] += shift;
    previous.translation[root] += shift;
}

}  // namespace eigentrack::host
