#pragma once
// Joint limits learnt from training motion files on the host.

#include <string>
#include <vector>

#include "eigentrack/joint_limits.hpp"

namespace eigentrack::host {

// Limits over every frame of the given BVH files (files or folders), each of
// which must have the skeleton's joints (matched by name; other joints are
// ignored). Throws std::runtime_error naming the file that does not fit.
JointLimits learnJointLimits(const Skeleton &skeleton, const std::vector<std::string> &paths, double marginRad);

}  // namespace eigentrack::host
