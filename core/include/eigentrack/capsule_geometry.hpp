#pragma once
// Ray–capsule intersection: the one implementation the renderer and the
// tracker's visibility test share.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace eigentrack {

// Capsule in some common frame (world or camera): the points within `radius`
// of the segment a–b.
struct CapsuleGeometry {
    Eigen::Vector3d a, b;
    double radius;
};

// Smallest t > tMin with origin + t·direction on the capsule surface (the
// entry point); direction must be unit length. Returns false when the ray
// misses. normal (optional) receives the outward surface normal there.
bool intersectRayCapsule(const Eigen::Vector3d &origin, const Eigen::Vector3d &direction, const CapsuleGeometry &capsule,
                         double tMin, double &t, Eigen::Vector3d *normal = nullptr);

}  // namespace eigentrack
