#include "eigentrack/host/occluder_border.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <stdexcept>
#include <vector>

#include "eigentrack/host/body_parts.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/pose.hpp"

namespace eigentrack::host {
namespace {

double parseSeconds(const std::string &text, const std::string &whole, const char *what)
{
    char *end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(value))
        throw std::runtime_error("frame cut '" + whole + "': " + what + " '" + text + "' is not a number");
    return value;
}

// How far beyond the optical axis toward the edge a camera point lies, as
// a tangent: the point is outside the image when this exceeds the edge's
// (distance from the principal point in pixels) / focal length.
double towardEdge(ImageEdge edge, const Eigen::Vector3d &p)
{
    if (p.z() <= 1e-9) return std::numeric_limits<double>::infinity();  // behind the camera: never in view
    switch (edge) {
    case ImageEdge::Top: return -p.y() / p.z();
    case ImageEdge::Left: return -p.x() / p.z();
    case ImageEdge::Right: return p.x() / p.z();
    case ImageEdge::Bottom: break;
    }
    return p.y() / p.z();
}

double edgePixels(ImageEdge edge, const Camera &camera)
{
    switch (edge) {
    case ImageEdge::Top: return camera.cy;
    case ImageEdge::Left: return camera.cx;
    case ImageEdge::Right: return camera.width - 1 - camera.cx;
    case ImageEdge::Bottom: break;
    }
    return camera.height - 1 - camera.cy;
}

}  // namespace

const char *imageEdgeName(ImageEdge edge)
{
    switch (edge) {
    case ImageEdge::Top: return "top";
    case ImageEdge::Left: return "left";
    case ImageEdge::Right: return "right";
    case ImageEdge::Bottom: break;
    }
    return "bottom";
}

FrameCut parseFrameCut(const std::string &text)
{
    const std::size_t a = text.find(':'), b = a == std::string::npos ? a : text.find(':', a + 1);
    if (b == std::string::npos)
        throw std::runtime_error("frame cut '" + text + "' must be EDGE:PART:BEGIN-END, e.g. bottom:both-legs:11-14");
    FrameCut cut;
    const std::string edge = text.substr(0, a);
    if (edge == "bottom") cut.edge = ImageEdge::Bottom;
    else if (edge == "top") cut.edge = ImageEdge::Top;
    else if (edge == "left") cut.edge = ImageEdge::Left;
    else if (edge == "right") cut.edge = ImageEdge::Right;
    else throw std::runtime_error("frame cut '" + text + "': EDGE must be bottom, top, left or right, not '" + edge + "'");
    cut.part = text.substr(a + 1, b - a - 1);
    try {
        (void)bodyMaskByName(cut.part);
    } catch (const std::exception &e) {
        throw std::runtime_error("frame cut '" + text + "': " + e.what());
    }
    const std::string window = text.substr(b + 1);
    const std::size_t dash = window.find('-', 1);
    if (dash == std::string::npos)
        throw std::runtime_error("frame cut '" + text + "': the window must be BEGIN-END seconds, e.g. 11-14");
    cut.beginSeconds = parseSeconds(window.substr(0, dash), text, "BEGIN");
    cut.endSeconds = parseSeconds(window.substr(dash + 1), text, "END");
    if (cut.beginSeconds < 0 || !(cut.endSeconds > cut.beginSeconds))
        throw std::runtime_error("frame cut '" + text + "': the window must have 0 <= BEGIN < END");
    return cut;
}

FrameCutFit fitFrameCut(const FrameCut &cut, const BodyShape &shape, const Motion &motion, double fps,
                        const Camera &base)
{
    const Skeleton &skeleton = motion.skeleton;
    const std::vector<int> joints = bodyMaskJoints(skeleton, bodyMaskByName(cut.part));
    std::vector<int> capsules;
    for (int k = 0; k < shape.count; ++k)
        if (std::find(joints.begin(), joints.end(), shape.capsules[k].joint) != joints.end()) capsules.push_back(k);
    if (capsules.empty()) throw std::runtime_error("frame cut " + cut.part + ": the shape has no capsule on it");

    // Per frame, per capsule: the tangent beyond which more than half of
    // its 17 axis points (the coverage's) lie: the 9th largest.
    constexpr int kAxisPoints = 17;
    std::vector<double> allOut(motion.frameCount()), anyOut(motion.frameCount());
    Pose pose = Pose::rest(skeleton);
    WorldPose world;
    for (int f = 0; f < motion.frameCount(); ++f) {
        poseFromChannels(skeleton, motion.frames[f].data(), pose);
        forwardKinematics(skeleton, pose, world);
        double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
        for (int k : capsules) {
            const Capsule &c = shape.capsules[k];
            const Eigen::Vector3d a = world.joint[c.joint].apply(c.a), b = world.joint[c.joint].apply(c.b);
            double q[kAxisPoints];
            for (int i = 0; i < kAxisPoints; ++i)
                q[i] = towardEdge(cut.edge, base.toCamera(a + (i / (kAxisPoints - 1.0)) * (b - a)));
            std::nth_element(q, q + kAxisPoints / 2, q + kAxisPoints, std::greater<double>());
            lowest = std::min(lowest, q[kAxisPoints / 2]);
            highest = std::max(highest, q[kAxisPoints / 2]);
        }
        allOut[f] = lowest;
        anyOut[f] = highest;
    }

    const int first = std::max(0, static_cast<int>(std::ceil(cut.beginSeconds * fps - 1e-9)));
    const int last = std::min(motion.frameCount() - 1, static_cast<int>(std::floor(cut.endSeconds * fps + 1e-9)));
    if (first > last) throw std::runtime_error("frame cut " + cut.part + ": the window holds no rendered frame");
    // The edge's tangent that makes the most frames agree with the cut (the
    // part out in the window, in frame outside it); of equals, the widest
    // view. Candidates sit just inside each frame's own value.
    auto agreeing = [&](double t) {
        int count = 0;
        for (int f = 0; f < motion.frameCount(); ++f)
            count += (f >= first && f <= last) ? allOut[f] > t : !(allOut[f] > t);
        return count;
    };
    double threshold = 0;
    int best = -1;
    for (int f = 0; f < motion.frameCount(); ++f) {
        const double value = allOut[f];
        if (!std::isfinite(value)) continue;
        for (double t : {0.98 * value, value * 1.0000001}) {
            if (!(t > 1e-6)) continue;
            const int count = agreeing(t);
            if (count > best || (count == best && t > threshold)) best = count, threshold = t;
        }
    }
    int windowCut = 0;
    for (int f = first; f <= last; ++f) windowCut += allOut[f] > threshold;
    if (best < 0 || windowCut == 0)
        throw std::runtime_error(std::string("frame cut: the ") + cut.part + " does not reach past the camera's axis "
                                 "toward the " + imageEdgeName(cut.edge) + " edge in the window; move the camera "
                                 "(--camera-height-m, --azimuth-deg, --distance-m)");

    FrameCutFit fit;
    fit.camera = base;
    fit.camera.fx = fit.camera.fy = edgePixels(cut.edge, base) / threshold;
    for (int f = 0; f < motion.frameCount(); ++f) {
        if (f >= first && f <= last) {
            ++fit.windowFrames;
            if (allOut[f] > threshold) ++fit.windowCut;
        } else {
            ++fit.otherFrames;
            if (allOut[f] > threshold) ++fit.otherCut;
            if (anyOut[f] > threshold) ++fit.otherTouched;
        }
    }
    return fit;
}

}  // namespace eigentrack::host
