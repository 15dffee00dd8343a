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
// name the file, the line and the offending joint. Not re-entrant: the
// document is parsed in a static buffer (configuration is read at start-up).
Expected<BodyShape> loadShape(const char *path, const Skeleton &skeleton);
// Writes "to" as explicit points (and "from" where a capsule does not start
// at its joint's origin) and "mm_per_unit", numbers in their shortest form
// that reads back exactly, so that loadShape returns the same shape.
Status saveShape(const char *path, const Skeleton &skeleton, const BodyShape &shape);

// The documented defaults: one capsule per bone with radius proportional to
// its length (docs/shape.md). When the skeleton has more bones than
// kMaxCapsules, the kMaxCapsules largest capsules are kept; the overload
// below reports that case instead.
BodyShape defaultShape(const Skeleton &skeleton);
// The same, failing with ERANGE naming kMaxCapsules when the bones do not fit.
Status defaultShape(const Skeleton &skeleton, BodyShape &shape);

// Standing height in skeleton units (docs/shape.md): the larger of the rest
// pose's vertical extent and the straightened head-to-foot chain, so that
// skeletons whose rest pose is not upright (Bandai) are measured too.
double estimateBodyHeight(const Skeleton &skeleton);

// Millimetres per unit estimated from the standing height of the skeleton,
// assuming an adult of 1.70 m.
double estimateMmPerUnit(const Skeleton &skeleton);

}  // namespace eigentrack
