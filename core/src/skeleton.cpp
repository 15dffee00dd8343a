#include "eigentrack/skeleton.hpp"

#include <cctype>
#include <cstring>

namespace eigentrack {

const char *channelName(Channel c)
{
    static const char *const names[] = {"Xposition", "Yposition", "Zposition",
                                        "Xrotation", "Yrotation", "Zrotation"};
    return names[static_cast<int>(c)];
}

bool nameContains(const char *name, const char *word)
{
    const std::size_t n = std::strlen(word);
    for (const char *p = name; *p; ++p) {
        std::size_t i = 0;
        while (i < n && p[i] && std::tolower(static_cast<unsigned char>(p[i])) == word[i]) ++i;
        if (i == n) return true;
    }
    return false;
}

int Skeleton::find(const char *name) const
{
    for (int i = 0; i < jointCount_; ++i)
        if (std::strcmp(joints_[i].name, name) == 0) return i;
    return -1;
}

int Skeleton::childCount(int i) const
{
    int n = 0;
    for (int j = i + 1; j < jointCount_; ++j)
        if (joints_[j].parent == i) ++n;
    return n;
}

bool Skeleton::isAncestorOrSelf(int a, int b) const
{
    for (int j = b; j >= 0; j = joints_[j].parent)
        if (j == a) return true;
    return false;
}

Status Skeleton::addJoint(const Joint &joint)
{
    if (jointCount_ >= kMaxJoints)
        return Status::error(ERANGE, "skeleton has more than kMaxJoints = %d joints", kMaxJoints);
    if (joint.parent >= jointCount_ || (joint.parent < 0 && jointCount_ > 0))
        return Status::error(EINVAL, "joint '%s' has an invalid parent %d", joint.name, joint.parent);
    if (joint.channelCount < 0 || joint.channelCount > kMaxChannelsPerJoint)
        return Status::error(ERANGE, "joint '%s' has %d channels (kMaxChannelsPerJoint = %d)",
                             joint.name, joint.channelCount, kMaxChannelsPerJoint);
    Joint &j = joints_[jointCount_++];
    j = joint;
    j.firstChannel = channelCount_;
    channelCount_ += joint.channelCount;
    return Status::ok();
}

}  // namespace eigentrack
