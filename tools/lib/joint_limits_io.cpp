#include "eigentrack/host/joint_limits_io.hpp"

#include <stdexcept>

#include "eigentrack/host/motion.hpp"

namespace eigentrack::host {

namespace {

// For every joint of `target`, the joint of `source` with the same name.
std::vector<int> matchJoints(const Skeleton &target, const Skeleton &source, const std::string &path)
{
    std::vector<int> map(target.jointCount());
    for (int j = 0; j < target.jointCount(); ++j) {
        map[j] = source.find(target.joint(j).name);
        if (map[j] < 0)
            throw std::runtime_error(path + ": has no joint '" + target.joint(j).name + "' of the tracked skeleton");
    }
    return map;
}

}  // namespace

JointLimits learnJointLimits(const Skeleton &skeleton, const std::vector<std::string> &paths, double marginRad)
{
    std::vector<Motion> motions;
    std::vector<std::vector<int>> maps;
    for (const auto &p : paths)
        for (const auto &file : listBvhFiles(p)) {
            motions.push_back(loadMotion(file));
            maps.push_back(matchJoints(skeleton, motions.back().skeleton, file));
        }
    if (motions.empty()) throw std::runtime_error("no BVH files to learn joint limits from");
    JointLimitsBuilder builder(skeleton);
    Pose source, mapped = Pose::rest(skeleton);
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t m = 0; m < motions.size(); ++m)
            for (const auto &frame : motions[m].frames) {
                poseFromChannels(motions[m].skeleton, frame.data(), source);
                for (int j = 0; j < skeleton.jointCount(); ++j) mapped.rotation[j] = source.rotation[maps[m][j]];
                if (pass == 0) builder.addCentreSample(mapped);
                else builder.addRangeSample(mapped);
            }
    return builder.finish(marginRad);
}

}  // namespace eigentrack::host
