#pragma once
// Small skeletons for tests that need a few named joints rather than a
// bundled BVH.

#include <cstdio>
#include <initializer_list>

#include "eigentrack/skeleton.hpp"

namespace eigentrack::test {

// A joint called `name` below `parent` (−1 for the root) with these
// channels, in the order listed; offsets zero.
inline Joint joint(const char *name, int parent, std::initializer_list<Channel> channels = {})
{
    Joint j;
    std::snprintf(j.name, sizeof(j.name), "%s", name);
    j.parent = parent;
    for (Channel c : channels) j.channels[j.channelCount++] = c;
    return j;
}

}  // namespace eigentrack::test
