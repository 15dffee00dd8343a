#include "eigentrack/host/mirror.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "eigentrack/host/body_parts.hpp"

namespace eigentrack::host {

namespace {

const char *const kAxisNames[3] = {"x", "y", "z"};

Eigen::Vector3d reflect(const Eigen::Vector3d &v, int axis)
{
    // The check also tells the optimiser the index's range (g++ 12 warned
    // of an out-of-bounds subscript in the inlined copies without it).
    if (axis < 0 || axis > 2) throw std::logic_error("mirror: axis " + std::to_string(axis) + " is not x, y or z");
    Eigen::Vector3d out = v;
    out[axis] = -out[axis];
    return out;
}

// |a − M·b| as a share of the longer of the two; 0 when both vanish.
double mismatch(const Eigen::Vector3d &a, const Eigen::Vector3d &b, int axis)
{
    const double length = std::max(a.norm(), b.norm());
    if (length <= 1e-12) return 0.0;
    return (a - reflect(b, axis)).norm() / length;
}

std::string placeName(const Skeleton &skeleton, int joint, int counterpart, bool endSite)
{
    std::string place = skeleton.joint(joint).name;
    if (counterpart != joint) place += std::string(" and ") + skeleton.joint(counterpart).name;
    else place += " (a centre joint, its own mirror image)";
    if (endSite) place += " (End Sites)";
    return place;
}

std::string percent(double share)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.1f%%", 100.0 * share);
    return text;
}

}  // namespace

MirrorSymmetry findMirrorSymmetry(const Skeleton &skeleton, double tolerance)
{
    const int n = skeleton.jointCount();
    std::vector<int> counterpart(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
        const int k = counterpartJoint(skeleton, j);
        if (k < 0 && jointSide(skeleton, j) != BodySide::Centre)
            throw std::runtime_error(std::string("cannot mirror: joint '") + skeleton.joint(j).name +
                                     "' has no counterpart on the other side");
        counterpart[static_cast<std::size_t>(j)] = k < 0 ? j : k;
    }
    for (int j = 0; j < n; ++j) {
        const int k = counterpart[static_cast<std::size_t>(j)];
        const int parent = skeleton.joint(j).parent, otherParent = skeleton.joint(k).parent;
        const bool parentsMatch = parent < 0 ? otherParent < 0
                                             : otherParent >= 0 && counterpart[static_cast<std::size_t>(parent)] == otherParent;
        if (!parentsMatch || skeleton.joint(j).hasEndSite != skeleton.joint(k).hasEndSite)
            throw std::runtime_error("cannot mirror: " + placeName(skeleton, j, k, false) +
                                     " do not hang from mirrored parents with the same End Sites");
    }

    // The axis most joints agree with; of those, the one with the smallest
    // mismatch. Its worst place is what the error names.
    MirrorSymmetry best;
    int bestFailures = n + 1;
    for (int axis = 0; axis < 3; ++axis) {
        MirrorSymmetry candidate;
        candidate.axis = axis;
        candidate.counterpart = counterpart;
        int failures = 0;
        for (int j = 0; j < n; ++j) {
            const Joint &a = skeleton.joint(j);
            const int k = counterpart[static_cast<std::size_t>(j)];
            const Joint &b = skeleton.joint(k);
            // The root's offset only places the body in the world.
            const double offsetError = a.parent < 0 ? 0.0 : mismatch(a.offset, b.offset, axis);
            const double endError = a.hasEndSite ? mismatch(a.endSite, b.endSite, axis) : 0.0;
            if (j <= k) failures += offsetError > tolerance || endError > tolerance;  // each pair once
            if (offsetError > candidate.worstError) {
                candidate.worstError = offsetError;
                candidate.worstPlace = placeName(skeleton, j, k, false);
            }
            if (endError > candidate.worstError) {
                candidate.worstError = endError;
                candidate.worstPlace = placeName(skeleton, j, k, true);
            }
        }
        if (failures < bestFailures || (failures == bestFailures && candidate.worstError < best.worstError)) {
            best = candidate;
            bestFailures = failures;
        }
    }
    if (best.worstError > tolerance)
        throw std::runtime_error("cannot mirror: the rest offsets of " + best.worstPlace +
                                 " are not mirror images (" + std::to_string(bestFailures) +
                                 " of the pairs and centre joints break the symmetry about the best axis, " + kAxisNames[best.axis] +
                                 "; this one by " + percent(best.worstError) + " of the offset, tolerance " +
                                 percent(tolerance) + ")");
    return best;
}

void mirrorPose(const MirrorSymmetry &symmetry, const Skeleton &skeleton, const Pose &in, Pose &out)
{
    const int axis = symmetry.axis;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const int k = symmetry.counterpart[static_cast<std::size_t>(j)];
        const Eigen::Quaterniond &q = in.rotation[k];
        // M·R·M with det M = −1: the rotation axis (a pseudovector) becomes −M·v.
        Eigen::Vector3d v = -reflect(q.vec(), axis);
        out.rotation[j] = Eigen::Quaterniond(q.w(), v.x(), v.y(), v.z());
        out.translation[j] = reflect(in.translation[k], axis);
    }
}

Motion mirrorMotion(const Motion &motion, const MirrorSymmetry &symmetry)
{
    Motion mirrored = motion;
    Pose pose, image;
    const std::vector<double> *previous = nullptr;
    for (std::size_t f = 0; f < motion.frames.size(); ++f) {
        poseFromChannels(motion.skeleton, motion.frames[f].data(), pose);
        mirrorPose(symmetry, motion.skeleton, pose, image);
        channelsFromPose(motion.skeleton, image, previous ? previous->data() : nullptr, mirrored.frames[f].data());
        previous = &mirrored.frames[f];
    }
    return mirrored;
}

}  // namespace eigentrack::host
