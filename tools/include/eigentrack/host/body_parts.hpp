#pragma once
// Body parts of a BVH skeleton, found by joint names and structure: which
// side a joint is on, its left/right counterpart, and the joints of an arm,
// a leg or the head and neck. They name the masks of the completion
// benchmark and the pairs that --mirror swaps, on the CMU skeleton
// (LeftCollar, LHipJoint, lhand) and the Bandai one (Shoulder_L) alike.

#include <string>
#include <vector>

#include "eigentrack/skeleton.hpp"

namespace eigentrack::host {

enum class BodySide { Centre, Left, Right };

// The side a joint's name gives, in any letter case: "Left"/"Right"
// anywhere in it; a "_L"/"_R", ".L"/".R" or "-L"/"-R" ending; or an "L"/"R"
// in front of a capital (LHipJoint). A lower-case "l"/"r" in front (CMU's
// lhand) counts only when the skeleton has the other side's name, so that
// "lowerback" stays in the centre.
BodySide jointSide(const Skeleton &skeleton, int joint);
// The joint with the other side's name (LeftHip ↔ RightHip, Hand_L ↔
// Hand_R, LHipJoint ↔ RHipJoint, lhand ↔ rhand), or -1 for a centre joint
// or a missing counterpart.
int counterpartJoint(const Skeleton &skeleton, int joint);

enum class BodyPart { LeftArm, RightArm, LeftLeg, RightLeg, HeadNeck };
const char *bodyPartName(BodyPart part);  // "left arm", ...

// The topmost joint of a part:
// - an arm or a leg is the subtree of the topmost joint of that side whose
//   parent is not on that side (LeftCollar, Shoulder_L; LHipJoint,
//   UpperLeg_L). Of a side's two such subtrees the one whose names speak of
//   hands, wrists, elbows, arms, shoulders or clavicles is the arm and the
//   one that speaks of feet, ankles, knees, legs, hips or toes the leg; when
//   the names do not tell, the one further from the root is the arm;
// - the head and neck is the subtree of the topmost centre joint named
//   "neck" (or, without one, "head"), without any side joint below it.
// Throws std::runtime_error when the skeleton does not have the part.
int bodyPartRoot(const Skeleton &skeleton, BodyPart part);
// Every joint of the part, in skeleton order (the root's subtree, without
// side joints for the head and neck).
std::vector<int> bodyPartJoints(const Skeleton &skeleton, BodyPart part);

// A set of parts hidden together, by the names the benchmark uses:
// left-arm, right-arm, left-leg, right-leg, both-arms, both-legs, head-neck.
struct BodyMask {
    std::string name;
    std::vector<BodyPart> parts;
};
// Throws std::runtime_error listing the known names.
BodyMask bodyMaskByName(const std::string &name);
// The masks of the benchmark: left-arm, right-leg, both-arms, head-neck.
std::vector<BodyMask> defaultBodyMasks();
// The joints of every part of the mask, in skeleton order.
std::vector<int> bodyMaskJoints(const Skeleton &skeleton, const BodyMask &mask);

}  // namespace eigentrack::host
