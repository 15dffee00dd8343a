#include "eigentrack/host/framing.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "eigentrack/kinematics.hpp"
#include "eigentrack/pose.hpp"

namespace eigentrack::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

// +1 for a left-side joint name, -1 for a right-side one, 0 otherwise.
int side(const char *name)
{
    const std::size_t n = std::strlen(name);
    auto startsWith = [&](const char *p) { return std::strncmp(name, p, std::strlen(p)) == 0; };
    auto endsWith = [&](const char *s) { return n >= std::strlen(s) && std::strcmp(name + n - std::strlen(s), s) == 0; };
    if (startsWith("Left") || startsWith("left") || endsWith("_L") || endsWith("_l") || endsWith(".L")) return 1;
    if (startsWith("Right") || startsWith("right") || endsWith("_R") || endsWith("_r") || endsWith(".R")) return -1;
    // CMU's "LHipJoint", "RThumb": a capital L or R followed by another capital.
    if (n >= 2 && std::isupper(static_cast<unsigned char>(name[1]))) {
        if (name[0] == 'L') return 1;
        if (name[0] == 'R') return -1;
    }
    return 0;
}

int hipJoint(const Skeleton &skeleton)
{
    for (int j = 0; j < skeleton.jointCount(); ++j)
        if (skeleton.childCount(j) >= 2) return j;
    return 0;
}

}  // namespace

MotionExtent measureMotion(const BodyShape &shape, const Motion &motion, int maxFrames)
{
    const Skeleton &skeleton = motion.skeleton;
    if (motion.frames.empty()) throw std::runtime_error("the motion has no frames");
    const int frameCount = static_cast<int>(motion.frames.size());
    const int used = std::min(frameCount, std::max(1, maxFrames));
    const int hip = hipJoint(skeleton);

    MotionExtent extent;
    Eigen::Vector3d hipMin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hipMax = -hipMin;
    Eigen::Vector3d lateral = Eigen::Vector3d::Zero();
    double hipHeightSum = 0;
    extent.floorHeight = std::numeric_limits<double>::infinity();
    std::vector<double> heights;
    Pose pose = Pose::rest(skeleton);
    WorldPose world;
    for (int k = 0; k < used; ++k) {
        const int f = used == 1 ? 0 : static_cast<int>(std::lround(k * (frameCount - 1.0) / (used - 1.0)));
        poseFromChannels(skeleton, motion.frames[f].data(), pose);
        forwardKinematics(skeleton, pose, world);

        const Eigen::Vector3d h = world.joint[hip].t;
        hipMin = hipMin.cwiseMin(h);
        hipMax = hipMax.cwiseMax(h);
        hipHeightSum += h.y();

        Eigen::Vector3d left = Eigen::Vector3d::Zero(), right = Eigen::Vector3d::Zero();
        int lefts = 0, rights = 0;
        for (int j = 0; j < skeleton.jointCount(); ++j) {
            const int s = side(skeleton.joint(j).name);
            if (s > 0) left += world.joint[j].t, ++lefts;
            if (s < 0) right += world.joint[j].t, ++rights;
        }
        if (lefts > 0 && rights > 0) lateral += left / lefts - right / rights;

        double low = std::numeric_limits<double>::infinity(), high = -low;
        for (int c = 0; c < shape.count; ++c) {
            const Capsule &capsule = shape.capsules[c];
            if (capsule.joint < 0 || capsule.joint >= skeleton.jointCount()) continue;
            for (const Eigen::Vector3d &end : {capsule.a, capsule.b}) {
                const Eigen::Vector3d p = world.joint[capsule.joint].apply(end);
                extent.spheres.emplace_back(p.x(), p.y(), p.z(), capsule.radius);
                low = std::min(low, p.y() - capsule.radius);
                high = std::max(high, p.y() + capsule.radius);
            }
        }
        if (high >= low) heights.push_back(high - low);
        extent.floorHeight = std::min(extent.floorHeight, low);
    }
    extent.hipCentre = 0.5 * (hipMin + hipMax);
    extent.hipHeight = hipHeightSum / used;
    if (!std::isfinite(extent.floorHeight)) extent.floorHeight = hipMin.y();
    if (!heights.empty()) {
        std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
        extent.bodyHeight = heights[heights.size() / 2];
    }
    const Eigen::Vector3d forward = lateral.cross(Eigen::Vector3d::UnitY());
    const Eigen::Vector3d flat(forward.x(), 0, forward.z());
    if (flat.norm() > 1e-9 * std::max(1.0, lateral.norm())) extent.forward = flat.normalized();
    return extent;
}

Camera frameCamera(const MotionExtent &extent, double mmPerUnit, int width, int height, const FramingOptions &options)
{
    if (width <= 0 || height <= 0) throw std::runtime_error("the image size must be positive");
    if (!(options.distanceMm > 0)) throw std::runtime_error("the camera distance must be positive");
    const double unitsPerMm = 1.0 / mmPerUnit;
    const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
    const Eigen::Vector3d left = up.cross(extent.forward);
    const double azimuth = options.azimuthDeg * kPi / 180.0;
    const Eigen::Vector3d outward = std::cos(azimuth) * extent.forward + std::sin(azimuth) * left;
    const double distance = options.distanceMm * unitsPerMm;
    const double cameraY = options.heightMm >= 0 ? extent.floorHeight + options.heightMm * unitsPerMm
                                                 : extent.hipHeight + 350.0 * unitsPerMm;

    Camera camera;
    camera.width = width;
    camera.height = height;
    camera.cx = 0.5 * (width - 1);
    camera.cy = 0.5 * (height - 1);
    const Eigen::Vector3d centre = Eigen::Vector3d(extent.hipCentre.x(), cameraY, extent.hipCentre.z()) + distance * outward;
    const Eigen::Vector3d zAxis = -outward, yAxis = -up, xAxis = yAxis.cross(zAxis);
    camera.R.row(0) = xAxis.transpose();
    camera.R.row(1) = yAxis.transpose();
    camera.R.row(2) = zAxis.transpose();
    camera.t = -camera.R * centre;

    double focal = options.focalPx;
    if (!(focal > 0) && options.personHeightPx > 0) {
        if (!(extent.bodyHeight > 0)) throw std::runtime_error("the body has no height to frame");
        focal = options.personHeightPx * distance / extent.bodyHeight;
    }
    if (!(focal > 0)) {
        // Largest focal length keeping every end sphere (hence every capsule,
        // their convex hulls) inside the image less the margin.
        const double availableU = camera.cx - options.marginFraction * width;
        const double availableV = camera.cy - options.marginFraction * height;
        if (availableU <= 0 || availableV <= 0) throw std::runtime_error("the framing margin leaves no image");
        focal = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector4d &s : extent.spheres) {
            const Eigen::Vector3d c = camera.toCamera(s.head<3>());
            const double r = s.w();
            if (c.z() - r <= 0.05 * distance)
                throw std::runtime_error("the body comes within " + std::to_string(std::lround(c.z() * mmPerUnit)) +
                                         " mm of the camera plane; choose a larger distance");
            focal = std::min(focal, availableU * (c.z() - r) / (std::abs(c.x()) + r));
            focal = std::min(focal, availableV * (c.z() - r) / (std::abs(c.y()) + r));
        }
        if (!std::isfinite(focal)) throw std::runtime_error("the body has no capsules to frame");
        // Beyond 120° the image is no pinhole camera anyone would use.
        const double fieldOfView = 2 * std::atan(0.5 * width / focal) * 180 / kPi;
        if (fieldOfView > 120)
            throw std::runtime_error("the motion needs a horizontal field of view of " +
                                     std::to_string(std::lround(fieldOfView)) +
                                     " degrees to fit in the image; choose a larger distance");
    }
    camera.fx = camera.fy = focal;
    return camera;
}

Camera frameCameraForMotion(const BodyShape &shape, const Motion &motion, int width, int height,
                            const FramingOptions &options)
{
    return frameCamera(measureMotion(shape, motion), shape.mmPerUnit, width, height, options);
}

}  // namespace eigentrack::host
