#include "eigentrack/body_model.hpp"

#include <algorithm>
#include <cmath>

namespace eigentrack {

void BodyModel::update(const BodyShape &shape, const WorldPose &world, const Camera &camera)
{
    camera_ = &camera;
    count_ = shape.count;
    for (int i = 0; i < count_; ++i) {
        const Capsule &c = shape.capsules[i];
        const RigidTransform &frame = world.joint[c.joint];
        CapsuleGeometry &g = inCamera_[i];
        g.a = camera.toCamera(frame.apply(c.a));
        g.b = camera.toCamera(frame.apply(c.b));
        g.radius = c.radius;

        ScreenBounds &sb = bounds_[i];
        const double zNear = std::min(g.a.z(), g.b.z()) - g.radius;
        sb.inFront = zNear > 1e-6;
        if (!sb.inFront) {
            // Partly behind the camera: no finite bound; treat as everywhere.
            // The ends are set too: stale or never-set ones would reach the
            // rasteriser's float-to-int conversions.
            sb = {-1e9f, -1e9f, 1e9f, 1e9f, false};
            stadiumA_[i] = stadiumB_[i] = Eigen::Vector2d::Zero();
            stadiumRadius_[i] = 1e9;
            continue;
        }
        Eigen::Vector2d ua, ub;
        camera.project(g.a, ua);
        camera.project(g.b, ub);
        const double rPx = std::max(camera.fx, camera.fy) * g.radius / zNear;
        sb.minU = static_cast<float>(std::min(ua.x(), ub.x()) - rPx);
        sb.maxU = static_cast<float>(std::max(ua.x(), ub.x()) + rPx);
        sb.minV = static_cast<float>(std::min(ua.y(), ub.y()) - rPx);
        sb.maxV = static_cast<float>(std::max(ua.y(), ub.y()) + rPx);
        stadiumA_[i] = ua;
        stadiumB_[i] = ub;
        stadiumRadius_[i] = rPx;
    }
}

bool BodyModel::isOccluded(const Eigen::Vector3d &pCamera, int own) const
{
    Eigen::Vector2d uv;
    if (!camera_->project(pCamera, uv)) return false;
    const double depth = pCamera.norm();
    const Eigen::Vector3d dir = pCamera / depth;
    const float u = static_cast<float>(uv.x()), v = static_cast<float>(uv.y());
    for (int i = 0; i < count_; ++i) {
        if (i == own) continue;
        const ScreenBounds &sb = bounds_[i];
        if (u < sb.minU || u > sb.maxU || v < sb.minV || v > sb.maxV) continue;
        double t;
        // A small tolerance keeps points on touching capsules (a joint's
        // overlap) from hiding each other.
        if (intersectRayCapsule(Eigen::Vector3d::Zero(), dir, inCamera_[i], 0.0, t) && t < depth * (1.0 - 1e-3) - 0.05 * inCamera_[i].radius)
            return true;
    }
    return false;
}

bool BodyModel::coversPixel(double u, double v, int except) const
{
    const Eigen::Vector3d dir =
        Eigen::Vector3d((u - camera_->cx) / camera_->fx, (v - camera_->cy) / camera_->fy, 1.0).normalized();
    const float fu = static_cast<float>(u), fv = static_cast<float>(v);
    for (int i = 0; i < count_; ++i) {
        if (i == except) continue;
        const ScreenBounds &sb = bounds_[i];
        if (fu < sb.minU || fu > sb.maxU || fv < sb.minV || fv > sb.maxV) continue;
        double t;
        if (intersectRayCapsule(Eigen::Vector3d::Zero(), dir, inCamera_[i], 0.0, t)) return true;
    }
    return false;
}

bool BodyModel::sidePoints(int i, int k, int n, Eigen::Vector3d &centre, Eigen::Vector3d &left,
                           Eigen::Vector3d &right) const
{
    const CapsuleGeometry &g = inCamera_[i];
    const Eigen::Vector3d axis = g.b - g.a;
    if (axis.norm() < 1e-6) return false;
    centre = g.a + (k + 0.5) / n * axis;
    const Eigen::Vector3d side = axis.cross(centre);
    if (side.norm() < 1e-9 * axis.norm()) return false;
    const Eigen::Vector3d offset = g.radius * side.normalized();
    left = centre + offset;
    right = centre - offset;
    return true;
}

bool BodyModel::capTip(int i, int end, Eigen::Vector3d &centre, Eigen::Vector3d &tip) const
{
    const CapsuleGeometry &g = inCamera_[i];
    const Eigen::Vector3d axis = g.b - g.a;
    const double length = axis.norm();
    const Eigen::Vector3d d = length > 1e-9 ? Eigen::Vector3d(axis / length) : Eigen::Vector3d::UnitY();
    centre = end ? g.b : g.a;
    const Eigen::Vector3d out = end ? d : Eigen::Vector3d(-d);
    const Eigen::Vector3d view = centre.normalized();
    const Eigen::Vector3d w = out - out.dot(view) * view;
    if (w.norm() < 0.3) return false;
    tip = centre + g.radius * w.normalized();
    return true;
}

void BodyModel::stadium(int i, Eigen::Vector2d &a, Eigen::Vector2d &b, double &radiusPx) const
{
    a = stadiumA_[i];
    b = stadiumB_[i];
    radiusPx = stadiumRadius_[i];
}

}  // namespace eigentrack
