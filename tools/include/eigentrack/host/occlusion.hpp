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
    double visible = 0.25;  // hidden: less than this fraction of the capsules' image is not covered
};

struct HiddenJoint {
    int joint = -1;
    std::string why;         // "out-of-frame", "occluder" or "self"
    double visible = 0;      // the capsules' visible fraction (0 when out of frame)
};

// In this order: out-of-frame when less than inFrame of every capsule's
// axis is inside the image; else, when less than `visible` of the samples
// meeting its capsules see them, occluder when at least as many of the
// hidden samples have an occluder in front as have only the body in front,
// and self otherwise.
std::vector<HiddenJoint> hiddenJoints(const Skeleton &skeleton, const BodyShape &shape,
                                      const std::vector<CapsuleCoverage> &coverage,
                                      const OcclusionThresholds &thresholds = {});

// occlusion.json read back: per frame, the hidden joints. Joints the
// skeleton does not have are an error, as are a frame out of sequence or a
// reason other than the three. The file is read one frame object at a time
// with the core's JSON reader, so it may be larger than kMaxJsonBytes.
// Throws std::runtime_error naming the file, line and column.
struct OcclusionTruth {
    OcclusionThresholds thresholds;
    std::vector<std::vector<HiddenJoint>> frames;

    // Whether joint is listed in frame (false beyond the last frame).
    bool isHidden(int frame, int joint) const;
};
OcclusionTruth loadOcclusion(const std::string &path, const Skeleton &skeleton);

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
