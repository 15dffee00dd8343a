#pragma once
// The kinematic tree read from a BVH HIERARCHY: joints in file order (every
// parent precedes its children), their rest offsets and channel lists.

#include <Eigen/Core>
#include <cstdint>

#include "eigentrack/capacity.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

enum class Channel : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

inline bool isRotation(Channel c) { return c >= Channel::Xrotation; }
// Axis index 0..2 of a position or rotation channel.
inline int channelAxis(Channel c) { return static_cast<int>(c) % 3; }
const char *channelName(Channel c);
// True when a joint name contains `word` (lower case), in any letter case:
// the name rules of the default fixed joints and the default shape.
bool nameContains(const char *name, const char *word);

struct Joint {
    char name[kMaxJointNameLength] = {};
    int parent = -1;  // index into Skeleton::joints, -1 for the root
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    int channelCount = 0;
    Channel channels[kMaxChannelsPerJoint] = {};
    int firstChannel = 0;  // index of channels[0] in a MOTION frame
    bool hasEndSite = false;
    Eigen::Vector3d endSite = Eigen::Vector3d::Zero();  // End Site offset, if any
};

class Skeleton {
public:
    int jointCount() const { return jointCount_; }
    int channelCount() const { return channelCount_; }
    const Joint &joint(int i) const { return joints_[i]; }
    Joint &joint(int i) { return joints_[i]; }

    // Index of the joint with this exact name, or -1.
    int find(const char *name) const;
    // Number of direct children of joint i.
    int childCount(int i) const;
    // True when joint a is joint b or one of b's ancestors.
    bool isAncestorOrSelf(int a, int b) const;

    // Appends a joint; parents must be added before their children. Fails
    // with ERANGE naming the capacity when the skeleton is full.
    Status addJoint(const Joint &joint);

private:
    int jointCount_ = 0;
    int channelCount_ = 0;
    Joint joints_[kMaxJoints];
};

}  // namespace eigentrack
