#include "eigentrack/host/occlusion.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace eigentrack::host {
namespace {

std::string jsonEscaped(const char *text)
{
    std::string out;
    for (const char *c = text; *c; ++c) {
        if (*c == '"' || *c == '\\') out += '\\';
        out += *c;
    }
    return out;
}

}  // namespace

std::vector<HiddenJoint> hiddenJoints(const Skeleton &skeleton, const BodyShape &shape,
                                      const std::vector<CapsuleCoverage> &coverage,
                                      const OcclusionThresholds &thresholds)
{
    std::vector<HiddenJoint> hidden;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        bool hasCapsule = false;
        double inFrame = 0;
        int samples = 0, visibleSamples = 0;
        for (int k = 0; k < shape.count && k < static_cast<int>(coverage.size()); ++k) {
            if (shape.capsules[k].joint != j) continue;
            hasCapsule = true;
            inFrame = std::max(inFrame, coverage[k].inFrame);
            samples += coverage[k].samples;
            visibleSamples += coverage[k].visibleSamples;
        }
        if (!hasCapsule) continue;
        const double visible = samples > 0 ? static_cast<double>(visibleSamples) / samples : 0.0;
        if (inFrame < thresholds.inFrame) hidden.push_back({j, "out-of-frame", visible});
        else if (visible < thresholds.visible) hidden.push_back({j, "self", visible});
    }
    return hidden;
}

OcclusionWriter::OcclusionWriter(const std::string &path, const OcclusionThresholds &thresholds) : path_(path)
{
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) throw std::runtime_error(path + ": cannot create (" + std::strerror(errno) + ")");
    std::fprintf(file_, "{\n  \"thresholds\": {\"in_frame\": %.17g, \"visible\": %.17g},\n  \"frames\": [",
                 thresholds.inFrame, thresholds.visible);
}

OcclusionWriter::~OcclusionWriter()
{
    if (file_) std::fclose(file_);
}

void OcclusionWriter::writeFrame(const Skeleton &skeleton, const std::vector<HiddenJoint> &hidden)
{
    if (!file_) throw std::runtime_error(path_ + ": written after close");
    std::fprintf(file_, "%s\n    {\"frame\": %d, \"hidden\": [", frames_ ? "," : "", frames_);
    for (std::size_t i = 0; i < hidden.size(); ++i)
        std::fprintf(file_, "%s{\"joint\": \"%s\", \"why\": \"%s\", \"visible\": %.3f}", i ? ", " : "",
                     jsonEscaped(skeleton.joint(hidden[i].joint).name).c_str(), hidden[i].why.c_str(),
                     hidden[i].visible);
    std::fputs("]}", file_);
    ++frames_;
}

void OcclusionWriter::close()
{
    if (!file_) return;
    std::fputs(frames_ ? "\n  ]\n}\n" : "]\n}\n", file_);
    const bool ok = !std::ferror(file_);
    std::FILE *file = file_;
    file_ = nullptr;
    if (std::fclose(file) != 0 || !ok) throw std::runtime_error(path_ + ": write failed");
}

}  // namespace eigentrack::host
