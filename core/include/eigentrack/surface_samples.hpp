#pragma once
// Body-fixed candidate points spread evenly over the capsule surfaces.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "eigentrack/shape.hpp"

namespace eigentrack {

// Single precision: thousands of these live in the tracker, and a body
// point needs no more than float's 1e-7 relative accuracy.
struct SurfaceSample {
    std::int16_t capsule = -1;
    std::int16_t joint = -1;
    Eigen::Vector3f local = Eigen::Vector3f::Zero();   // in the joint's frame
    Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // outward, joint frame
};

// Samples every capsule with points about `spacing` apart (skeleton units):
// rings around the cylinder and on the two hemispherical caps. Capsules are
// sampled in order, so the samples of one capsule are contiguous. Fails with
// ERANGE, naming kMaxSurfaceSamples, when `capacity` is too small.
Status generateSurfaceSamples(const BodyShape &shape, double spacing, SurfaceSample *out, int capacity, int &count);

}  // namespace eigentrack
