#pragma once
// Which joints a rendered frame hides, and why: the occlusion.json of a
// ground-truth sequence (docs/renderer.md, "occlusion.json").
//
// A joint is judged by the capsules that move with it (Capsule::joint): its
// rotation shows in the image only through them. Joints without capsules
// are never listed.

#include <cstdio>
#include <string>
#include <vector>

#include "eigentrack/host/renderer.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/skeleton.hpp"

namespace eigentrack::host {

struct OcclusionThresholds {
    double inFrame = 0.5;   // out-of-frame: less than this fraction of every capsule's axis is in the image
    double visible = 0.25;  // self: less than this fraction of the capsules' image is not covered by others
};

struct HiddenJoint {
    int joint = -1;
    std::string why;         // "out-of-frame" or "self"
    double visible = 0;      // the capsules' visible fraction (0 when out of frame)
};

std::vector<HiddenJoint> hiddenJoints(const Skeleton &skeleton, const BodyShape &shape,
                                      const std::vector<CapsuleCoverage> &coverage,
                                      const OcclusionThresholds &thresholds = {});

// Writes occlusion.json frame by frame (the file is complete after close()).
// Throws std::runtime_error naming the path on a failed write.
class OcclusionWriter {
public:
    OcclusionWriter(const std::string &path, const OcclusionThresholds &thresholds);
    ~OcclusionWriter();
    OcclusionWriter(const OcclusionWriter &) = delete;
    OcclusionWriter &operator=(const OcclusionWriter &) = delete;

    void writeFrame(const Skeleton &skeleton, const std::vector<HiddenJoint> &hidden);
    void close();

private:
    std::string path_;
    std::FILE *file_ = nullptr;
    int frames_ = 0;
};

}  // namespace eigentrack::host
