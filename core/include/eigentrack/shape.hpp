#pragma once
// The body's volume: capsules rigidly attached to joints (shape.json).

#include <Eigen/Core>

#include "eigentrack/capacity.hpp"
#include "eigentrack/skeleton.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

struct Capsule {
    int joint = -1;                                // the joint whose frame it moves with
    Eigen::Vector3d a = Eigen::Vector3d::Zero();   // axis end points, joint-local
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double radius = 0;
};

struct BodyShape {
    int count = 0;
    Capsule capsules[kMaxCapsules];
    // Millimetres per skeleton unit (from "units"/"mm_per_unit" of
    // shape.json, or estimated from the skeleton's height; docs/shape.md).
    double mmPerUnit = 10.0;
};

// Reads shape.json. Joint names are resolved against the skeleton; errors
// name the file, the line and the offending joint.
Expected<BodyShape> loadShape(const char *path, const Skeleton &skeleton);
Status saveShape(const char *path, const Skeleton &skeleton, const BodyShape &shape);

// The documented defaults: one capsule per bone with radius proportional to
// its length (docs/shape.md).
BodyShape defaultShape(const Skeleton &skeleton);

// Millimetres per unit estimated from the rest-pose height of the skeleton,
// assuming an adult of 1.70 m.
double estimateMmPerUnit(const Skeleton &skeleton);

}  // namespace eigentrack
