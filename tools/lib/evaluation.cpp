#include "eigentrack/host/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <numeric>
#include <ostream>
#include <stdexcept>

#include "eigentrack/kinematics.hpp"
#include "eigentrack/pose.hpp"

namespace eigentrack::host {

namespace {

const std::string kEndSiteSuffix = "_end";
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
// Below this length an OFFSET is a connector, not a bone: its end point
// coincides with its start and would be counted twice.
constexpr double kMinBoneLength = 1e-9;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// The topmost joint the tracker moves; joints above it (an extra root at the
// floor) carry no information about the body.
int bodyRoot(const Skeleton &skeleton)
{
    Expected<ParameterLayout> layout = ParameterLayout::create(skeleton);
    if (layout.isOk() && layout->rootJoint() >= 0) return layout->rootJoint();
    return 0;
}

void checkFrames(const Motion &motion, const char *which)
{
    const std::size_t channels = static_cast<std::size_t>(motion.skeleton.channelCount());
    for (std::size_t f = 0; f < motion.frames.size(); ++f)
        if (motion.frames[f].size() != channels)
            throw std::runtime_error(std::string("frame ") + std::to_string(f) + " of the " + which + " has " +
                                     std::to_string(motion.frames[f].size()) + " values, the skeleton " +
                                     std::to_string(channels) + " channels");
}

std::vector<ScoredPoint> selectPoints(const Skeleton &skeleton, const EvaluationOptions &options)
{
    std::vector<ScoredPoint> points;
    if (options.joints.empty()) {
        points = defaultScoredPoints(skeleton);
    } else {
        for (const std::string &name : options.joints) {
            ScoredPoint p = scoredPointByName(skeleton, name);
            const bool duplicate = std::any_of(points.begin(), points.end(),
                                               [&](const ScoredPoint &q) { return q.name == p.name; });
            if (!duplicate) points.push_back(p);
        }
    }
    for (const std::string &name : options.exclude) {
        const std::string excluded = scoredPointByName(skeleton, name).name;
        points.erase(std::remove_if(points.begin(), points.end(),
                                    [&](const ScoredPoint &p) { return p.name == excluded; }),
                     points.end());
    }
    if (points.empty()) throw std::runtime_error("no joints left to score");
    return points;
}

Eigen::Vector3d pointPosition(const Skeleton &skeleton, const WorldPose &world, const ScoredPoint &point)
{
    const RigidTransform &frame = world.joint[point.joint];
    return point.endSite ? frame.apply(skeleton.joint(point.joint).endSite) : frame.t;
}

double angleBetweenDeg(const Eigen::Quaterniond &truth, const Eigen::Quaterniond &tracked)
{
    return logRotation(truth.conjugate() * tracked).norm() * kRadToDeg;
}

double mean(const std::vector<double> &values)
{
    if (values.empty()) return kNaN;
    return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

ErrorStatistics summariseOrNaN(const std::vector<double> &values)
{
    if (values.empty()) return ErrorStatistics{kNaN, kNaN, kNaN, kNaN};
    return summarise(values);
}

std::string csvField(const std::string &text)
{
    if (text.find_first_of(",\"\n") == std::string::npos) return text;
    std::string quoted = "\"";
    for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
}

std::string jsonString(const std::string &text)
{
    std::string out = "\"";
    for (unsigned char c : text) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += static_cast<char>(c);
        } else if (c < 0x20) {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
            out += escaped;
        } else {
            out += static_cast<char>(c);
        }
    }
    return out + "\"";
}

// JSON has no NaN: a statistic over nothing is null.
std::string jsonNumber(double value)
{
    if (!std::isfinite(value)) return "null";
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", value);
    return text;
}

std::string jsonStatistics(const ErrorStatistics &s)
{
    return "{\"mean\": " + jsonNumber(s.mean) + ", \"median\": " + jsonNumber(s.median) +
           ", \"p95\": " + jsonNumber(s.p95) + ", \"max\": " + jsonNumber(s.max) + "}";
}

}  // namespace

void checkSameSkeleton(const Skeleton &truth, const Skeleton &tracked)
{
    if (truth.jointCount() != tracked.jointCount())
        throw std::runtime_error("skeletons differ: the truth has " + std::to_string(truth.jointCount()) +
                                 " joints, the tracked motion " + std::to_string(tracked.jointCount()));
    for (int j = 0; j < truth.jointCount(); ++j) {
        const Joint &a = truth.joint(j);
        const Joint &b = tracked.joint(j);
        const std::string where = "skeletons differ at joint " + std::to_string(j) + ": ";
        if (std::string(a.name) != b.name)
            throw std::runtime_error(where + "'" + a.name + "' in the truth, '" + b.name + "' in the tracked motion");
        if (a.parent != b.parent)
            throw std::runtime_error(where + "'" + a.name + "' has a different parent in the tracked motion");
        if (a.hasEndSite != b.hasEndSite)
            throw std::runtime_error(where + "'" + a.name + "' has an End Site in only one of the motions");
    }
}

std::vector<ScoredPoint> defaultScoredPoints(const Skeleton &skeleton)
{
    std::vector<ScoredPoint> points;
    const int root = bodyRoot(skeleton);
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        if (!skeleton.isAncestorOrSelf(root, j)) continue;
        const Joint &joint = skeleton.joint(j);
        if (j == root || joint.offset.norm() > kMinBoneLength) points.push_back({joint.name, j, false});
        if (joint.hasEndSite && joint.endSite.norm() > kMinBoneLength)
            points.push_back({joint.name + kEndSiteSuffix, j, true});
    }
    return points;
}

ScoredPoint scoredPointByName(const Skeleton &skeleton, const std::string &name)
{
    const int joint = skeleton.find(name.c_str());
    if (joint >= 0) return {name, joint, false};
    const std::size_t n = name.size(), k = kEndSiteSuffix.size();
    if (n > k && name.compare(n - k, k, kEndSiteSuffix) == 0) {
        const int owner = skeleton.find(name.substr(0, n - k).c_str());
        if (owner >= 0 && skeleton.joint(owner).hasEndSite) return {name, owner, true};
    }
    throw std::runtime_error("unknown joint '" + name + "' (joint names, or <joint>" + kEndSiteSuffix +
                             " for an End Site)");
}

double percentile(std::vector<double> values, double p)
{
    if (values.empty()) throw std::invalid_argument("percentile of an empty list");
    std::sort(values.begin(), values.end());
    const double position = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
    const std::size_t below = static_cast<std::size_t>(std::floor(position));
    const std::size_t above = std::min(below + 1, values.size() - 1);
    const double fraction = position - static_cast<double>(below);
    return values[below] + fraction * (values[above] - values[below]);
}

ErrorStatistics summarise(const std::vector<double> &values)
{
    if (values.empty()) throw std::invalid_argument("statistics of an empty list");
    ErrorStatistics s;
    s.mean = mean(values);
    s.median = percentile(values, 50);
    s.p95 = percentile(values, 95);
    s.max = *std::max_element(values.begin(), values.end());
    return s;
}

Evaluation evaluate(const Motion &truth, const Motion &tracked, const EvaluationOptions &options)
{
    if (!(options.mmPerUnit > 0) || !std::isfinite(options.mmPerUnit))
        throw std::runtime_error("millimetres per unit must be a positive number, got " +
                                 std::to_string(options.mmPerUnit));
    checkSameSkeleton(truth.skeleton, tracked.skeleton);
    checkFrames(truth, "truth");
    checkFrames(tracked, "tracked motion");

    Evaluation result;
    result.mmPerUnit = options.mmPerUnit;
    result.truthFrameCount = static_cast<int>(truth.frames.size());
    result.trackedFrameCount = static_cast<int>(tracked.frames.size());
    result.lengthMismatch = result.truthFrameCount != result.trackedFrameCount;
    if (result.lengthMismatch && !options.allowLengthMismatch)
        throw std::runtime_error("frame counts differ: the truth has " + std::to_string(result.truthFrameCount) +
                                 " frames, the tracked motion " + std::to_string(result.trackedFrameCount));
    const int common = std::min(result.truthFrameCount, result.trackedFrameCount);
    if (common == 0) throw std::runtime_error("no frames to score");
    const int first = options.firstFrame;
    const int last = options.lastFrame < 0 ? common - 1 : options.lastFrame;
    if (first < 0 || first > last || last >= common)
        throw std::runtime_error("frame range " + std::to_string(first) + "-" + std::to_string(last) +
                                 " is outside frames 0-" + std::to_string(common - 1));

    result.points = selectPoints(truth.skeleton, options);
    for (const ScoredPoint &p : result.points)
        if (!p.endSite) result.angleJoints.push_back(p);

    const int root = bodyRoot(truth.skeleton);
    Pose truthPose, trackedPose;
    WorldPose truthWorld, trackedWorld;
    for (int f = first; f <= last; ++f) {
        poseFromChannels(truth.skeleton, truth.frames[f].data(), truthPose);
        poseFromChannels(tracked.skeleton, tracked.frames[f].data(), trackedPose);
        forwardKinematics(truth.skeleton, truthPose, truthWorld);
        forwardKinematics(tracked.skeleton, trackedPose, trackedWorld);

        FrameErrors e;
        e.frame = f;
        e.time = f * truth.frameTime;
        const Eigen::Vector3d rootError = trackedWorld.joint[root].t - truthWorld.joint[root].t;
        for (const ScoredPoint &p : result.points) {
            const Eigen::Vector3d d = pointPosition(tracked.skeleton, trackedWorld, p) -
                                      pointPosition(truth.skeleton, truthWorld, p);
            e.positionMm.push_back(d.norm() * options.mmPerUnit);
            e.rootAlignedMm.push_back((d - rootError).norm() * options.mmPerUnit);
        }
        for (const ScoredPoint &p : result.angleJoints) {
            const int j = p.joint;
            e.globalAngleDeg.push_back(angleBetweenDeg(Eigen::Quaterniond(truthWorld.joint[j].R),
                                                       Eigen::Quaterniond(trackedWorld.joint[j].R)));
            e.localAngleDeg.push_back(angleBetweenDeg(truthPose.rotation[j], trackedPose.rotation[j]));
        }
        e.mpjpeMm = mean(e.positionMm);
        e.rootAlignedMpjpeMm = mean(e.rootAlignedMm);
        e.meanGlobalAngleDeg = mean(e.globalAngleDeg);
        e.meanLocalAngleDeg = mean(e.localAngleDeg);
        result.frames.push_back(std::move(e));
    }

    std::vector<double> mpjpe, rootAligned, global, local;
    for (const FrameErrors &e : result.frames) {
        mpjpe.push_back(e.mpjpeMm);
        rootAligned.push_back(e.rootAlignedMpjpeMm);
        if (!result.angleJoints.empty()) {
            global.push_back(e.meanGlobalAngleDeg);
            local.push_back(e.meanLocalAngleDeg);
        }
    }
    result.mpjpeMm = summarise(mpjpe);
    result.rootAlignedMpjpeMm = summarise(rootAligned);
    result.globalAngleDeg = summariseOrNaN(global);
    result.localAngleDeg = summariseOrNaN(local);

    const double frames = static_cast<double>(result.frames.size());
    result.pointMeanMm.assign(result.points.size(), 0.0);
    result.jointMeanGlobalDeg.assign(result.angleJoints.size(), 0.0);
    result.jointMeanLocalDeg.assign(result.angleJoints.size(), 0.0);
    for (const FrameErrors &e : result.frames) {
        for (std::size_t i = 0; i < e.positionMm.size(); ++i) result.pointMeanMm[i] += e.positionMm[i] / frames;
        for (std::size_t i = 0; i < e.globalAngleDeg.size(); ++i) {
            result.jointMeanGlobalDeg[i] += e.globalAngleDeg[i] / frames;
            result.jointMeanLocalDeg[i] += e.localAngleDeg[i] / frames;
        }
    }
    return result;
}

void writeErrorsCsv(std::ostream &out, const Evaluation &evaluation)
{
    out << "frame,time,mpjpe_mm,angle_deg,local_angle_deg";
    for (const ScoredPoint &p : evaluation.points) out << ',' << csvField(p.name + "_mm");
    for (const ScoredPoint &p : evaluation.angleJoints)
        out << ',' << csvField(p.name + "_deg") << ',' << csvField(p.name + "_local_deg");
    out << '\n';
    out << std::fixed;
    for (const FrameErrors &e : evaluation.frames) {
        out << e.frame << ',' << std::setprecision(6) << e.time << std::setprecision(4) << ',' << e.mpjpeMm << ','
            << e.meanGlobalAngleDeg << ',' << e.meanLocalAngleDeg;
        for (double v : e.positionMm) out << ',' << v;
        for (std::size_t i = 0; i < e.globalAngleDeg.size(); ++i)
            out << ',' << e.globalAngleDeg[i] << ',' << e.localAngleDeg[i];
        out << '\n';
    }
    out << std::defaultfloat;
}

void writeSummaryJson(std::ostream &out, const Evaluation &evaluation)
{
    const FrameErrors &first = evaluation.frames.front();
    const FrameErrors &last = evaluation.frames.back();
    out << "{\n"
        << "  \"frames\": " << evaluation.frames.size() << ",\n"
        << "  \"first_frame\": " << first.frame << ",\n"
        << "  \"last_frame\": " << last.frame << ",\n"
        << "  \"truth_frames\": " << evaluation.truthFrameCount << ",\n"
        << "  \"tracked_frames\": " << evaluation.trackedFrameCount << ",\n"
        << "  \"length_mismatch\": " << (evaluation.lengthMismatch ? "true" : "false") << ",\n"
        << "  \"mm_per_unit\": " << jsonNumber(evaluation.mmPerUnit) << ",\n"
        << "  \"mpjpe_mm\": " << jsonStatistics(evaluation.mpjpeMm) << ",\n"
        << "  \"root_aligned_mpjpe_mm\": " << jsonStatistics(evaluation.rootAlignedMpjpeMm) << ",\n"
        << "  \"global_angle_deg\": " << jsonStatistics(evaluation.globalAngleDeg) << ",\n"
        << "  \"local_angle_deg\": " << jsonStatistics(evaluation.localAngleDeg) << ",\n"
        << "  \"points\": [";
    std::size_t angleIndex = 0;
    for (std::size_t i = 0; i < evaluation.points.size(); ++i) {
        const ScoredPoint &p = evaluation.points[i];
        out << (i ? ",\n" : "\n") << "    {\"name\": " << jsonString(p.name)
            << ", \"end_site\": " << (p.endSite ? "true" : "false")
            << ", \"mean_mm\": " << jsonNumber(evaluation.pointMeanMm[i]);
        if (!p.endSite) {
            out << ", \"mean_global_deg\": " << jsonNumber(evaluation.jointMeanGlobalDeg[angleIndex])
                << ", \"mean_local_deg\": " << jsonNumber(evaluation.jointMeanLocalDeg[angleIndex]);
            ++angleIndex;
        }
        out << "}";
    }
    out << "\n  ]\n}\n";
}

std::vector<int> worstPoints(const Evaluation &evaluation, int n)
{
    std::vector<int> order(evaluation.points.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return evaluation.pointMeanMm[a] > evaluation.pointMeanMm[b]; });
    if (n >= 0 && static_cast<std::size_t>(n) < order.size()) order.resize(n);
    return order;
}

}  // namespace eigentrack::host
