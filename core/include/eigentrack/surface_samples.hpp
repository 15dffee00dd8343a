#pragma once
// Body-fixed candidate points spread evenly over the capsule surfaces.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "eigentrack/shape.hpp"

namespace eigentrack {

struct SurfaceSample {
    int capsule = -1;
    int joint = -1;
    Eigen::Vector3d local = Eigen::Vector3d::Zero();   // in the joint's frame
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // outward, joint frame
};

// Samples every capsule with points about `spacing` apart (skeleton units):
// rings around the cylinder and on the two hemispherical caps. Capsules are
// sampled in order, so the samples of one capsule are contiguous. Fails with
// ERANGE, naming kMaxSurfaceSamples, when `capacity` is too small.
Status generateSurfaceSamples(const BodyShape &shape, double spacing, SurfaceSample *out, int capacity, int &count);

}  // namespace eigentrack
