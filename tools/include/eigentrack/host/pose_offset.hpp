#pragma once
// A known error put into a pair of poses, for measuring how far one solve
// of the tracker pulls it back (`track --one-step-offset`, docs/tracker.md,
// "The contraction").
//
// Both poses (the current one and the previous one the prediction carries
// on from) get the same change, so the motion between them, and with it the
// prediction's velocity, stays true: what the solve sees is a body that is
// off, not one that moves wrongly.

#include <cstdint>

#include "eigentrack/pose.hpp"
#include "eigentrack/skeleton.hpp"

namespace eigentrack::host {

struct PoseOffset {
    double rotationRad = 0;       // every free joint turned by this about its own drawn axis
    double rootTranslation = 0;   // the root moved this far (skeleton units) in a drawn direction
    std::uint32_t seed = 0;       // the draws; the same seed gives the same offset
};

// Turns every joint that `layout` leaves free by offset.rotationRad about an
// axis drawn uniformly on the sphere (in the joint's own frame), and moves
// the layout's root by offset.rootTranslation in a drawn direction, in both
// poses alike.
void applyPoseOffset(const Skeleton &skeleton, const ParameterLayout &layout, const PoseOffset &offset, Pose &current,
                     Pose &previous);

}  // namespace eigentrack::host
