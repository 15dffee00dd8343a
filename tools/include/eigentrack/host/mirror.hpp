#pragma once
// Left/right mirrored copies of motion, for training (`train --mirror`).
//
// Mirroring reflects the motion through a plane of the skeleton's rest pose,
// x ↦ M·x with M = diag(±1) negating one axis, and swaps the joints of each
// left/right pair (body_parts.hpp names them). A joint's local rotation R
// becomes M·R'·M, R' being its counterpart's rotation; for a quaternion
// (w, v) that keeps w and v's component along the axis and negates the
// other two. Translations become M·t'. This is the mirror image of the
// person only when every joint's rest frame is the mirror image of its
// counterpart's, which is the case when the rest offsets of every pair (and
// of every centre joint, with itself) are mirror images about that one axis:
// the CMU skeleton (about x), but not the Bandai one, whose joint frames
// mirror about a different axis at the shoulders, the arms and the legs.
// Such skeletons are refused with the pair that breaks the symmetry.

#include <string>
#include <vector>

#include "eigentrack/host/motion.hpp"
#include "eigentrack/pose.hpp"
#include "eigentrack/skeleton.hpp"

namespace eigentrack::host {

// Largest mismatch accepted between a rest offset and its counterpart's
// mirror image, as a share of the longer of the two (real subjects are not
// exactly symmetric: CMU subject 131's shoulder offsets differ by 10%).
inline constexpr double kDefaultMirrorTolerance = 0.15;

struct MirrorSymmetry {
    int axis = 0;                  // the axis the mirror negates (0 = x, 1 = y, 2 = z)
    std::vector<int> counterpart;  // per joint: its mirror image (itself in the centre)
    double worstError = 0.0;       // the largest mismatch found, as a share of the offset
    std::string worstPlace;        // where: "LeftShoulder and RightShoulder"
};

// The mirror axis whose worst mismatch is smallest. Throws
// std::runtime_error when a side joint has no counterpart, when pairs do
// not hang from mirrored parents or when even the best axis exceeds the
// tolerance, naming the pair (or centre joint) that breaks the symmetry.
MirrorSymmetry findMirrorSymmetry(const Skeleton &skeleton, double tolerance = kDefaultMirrorTolerance);

// The mirror image of a pose (rotations and translations of every joint).
// in and out may not be the same object.
void mirrorPose(const MirrorSymmetry &symmetry, const Skeleton &skeleton, const Pose &in, Pose &out);

// The mirror image of a whole motion, on the same skeleton. Euler angles are
// chosen nearest to the previous mirrored frame, so the result is as
// continuous as the input.
Motion mirrorMotion(const Motion &motion, const MirrorSymmetry &symmetry);

}  // namespace eigentrack::host
