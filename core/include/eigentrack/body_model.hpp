#pragma once
// The body as the camera sees it in one pose: capsules in camera coordinates,
// their screen-space bounds, and the depth tests that decide what is visible.

#include <Eigen/Core>

#include "eigentrack/camera.hpp"
#include "eigentrack/capsule_geometry.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/shape.hpp"

namespace eigentrack {

class BodyModel {
public:
    struct ScreenBounds {
        float minU, minV, maxU, maxV;
        bool inFront;  // both end spheres entirely in front of the camera
    };

    // Places every capsule of `shape` for the pose `world`, as seen by `camera`.
    void update(const BodyShape &shape, const WorldPose &world, const Camera &camera);

    int capsuleCount() const { return count_; }
    const CapsuleGeometry &capsule(int i) const { return inCamera_[i]; }
    const ScreenBounds &bounds(int i) const { return bounds_[i]; }

    // True when a capsule other than `own` lies on the ray from the camera
    // centre to pCamera, in front of it (self-occlusion by a depth test).
    bool isOccluded(const Eigen::Vector3d &pCamera, int own) const;
    // True when the ray through pixel (u, v) hits any capsule other than `except`.
    bool coversPixel(double u, double v, int except = -1) const;

    // The two points of capsule i's side silhouette at axial position
    // (k + 0.5)/n: perpendicular to the axis and to the view ray through the
    // axis point `centre`. False for a sphere or an axis along the view ray.
    bool sidePoints(int i, int k, int n, Eigen::Vector3d &centre, Eigen::Vector3d &left,
                    Eigen::Vector3d &right) const;

    // The tip of capsule i's cap at end b (end = 1, towards the child joint)
    // or a (end = 0): its centre and the point of the cap farthest along
    // the axis as seen from the camera. False when the axis points nearly
    // at the camera, where a cap shows no tip.
    bool capTip(int i, int end, Eigen::Vector3d &centre, Eigen::Vector3d &tip) const;

    // 2D stadium of capsule i (projected end points and the larger projected
    // radius), conservative for rasterising masks.
    void stadium(int i, Eigen::Vector2d &a, Eigen::Vector2d &b, double &radiusPx) const;

private:
    int count_ = 0;
    const Camera *camera_ = nullptr;
    CapsuleGeometry inCamera_[kMaxCapsules];
    ScreenBounds bounds_[kMaxCapsules];
    Eigen::Vector2d stadiumA_[kMaxCapsules], stadiumB_[kMaxCapsules];
    double stadiumRadius_[kMaxCapsules] = {};
};

}  // namespace eigentrack
