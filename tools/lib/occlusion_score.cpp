#include "eigentrack/host/occlusion_score.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "eigentrack/json.hpp"

namespace eigentrack::host {
namespace {

bool counts(const HiddenJoint &hidden, const OcclusionScoreOptions &options)
{
    return options.reasons.empty() ||
           std::find(options.reasons.begin(), options.reasons.end(), hidden.why) != options.reasons.end();
}

bool hiddenFor(const OcclusionTruth &occlusion, int frame, int joint, const OcclusionScoreOptions &options)
{
    if (frame < 0 || frame >= static_cast<int>(occlusion.frames.size())) return false;
    for (const HiddenJoint &h : occlusion.frames[frame])
        if (h.joint == joint && counts(h, options)) return true;
    return false;
}

}  // namespace

OcclusionScore scoreOcclusion(const Evaluation &evaluation, const OcclusionTruth &occlusion,
                              const OcclusionScoreOptions &options)
{
    OcclusionScore score;
    double hiddenSum = 0, visibleSum = 0, hiddenAlignedSum = 0, visibleAlignedSum = 0;
    const int frames = static_cast<int>(evaluation.frames.size());
    for (const FrameErrors &f : evaluation.frames)
        for (std::size_t i = 0; i < evaluation.points.size(); ++i) {
            if (hiddenFor(occlusion, f.frame, evaluation.points[i].joint, options)) {
                hiddenSum += f.positionMm[i];
                hiddenAlignedSum += f.rootAlignedMm[i];
                ++score.hiddenPairs;
            } else {
                visibleSum += f.positionMm[i];
                visibleAlignedSum += f.rootAlignedMm[i];
                ++score.visiblePairs;
            }
        }
    if (score.hiddenPairs) {
        score.hiddenMpjpeMm = hiddenSum / score.hiddenPairs;
        score.hiddenRootAlignedMm = hiddenAlignedSum / score.hiddenPairs;
    }
    if (score.visiblePairs) {
        score.visibleMpjpeMm = visibleSum / score.visiblePairs;
        score.visibleRootAlignedMm = visibleAlignedSum / score.visiblePairs;
    }

    // Episodes are judged on the joint's own origin (End Sites share it).
    double reacquireSum = 0;
    for (std::size_t i = 0; i < evaluation.points.size(); ++i) {
        if (evaluation.points[i].endSite) continue;
        const int joint = evaluation.points[i].joint;
        for (int k = 1; k < frames; ++k) {
            const bool was = hiddenFor(occlusion, evaluation.frames[k - 1].frame, joint, options);
            const bool is = hiddenFor(occlusion, evaluation.frames[k].frame, joint, options);
            if (!was || is) continue;
            ++score.episodes;
            for (int r = k; r < frames; ++r) {
                if (hiddenFor(occlusion, evaluation.frames[r].frame, joint, options)) break;  // hidden again first
                if (evaluation.frames[r].positionMm[i] <= options.reacquiredMm) {
                    const double seconds = evaluation.frames[r].time - evaluation.frames[k].time;
                    ++score.reacquired;
                    reacquireSum += seconds;
                    score.maxReacquireSeconds = std::max(score.maxReacquireSeconds, seconds);
                    break;
                }
            }
        }
    }
    if (score.reacquired) score.meanReacquireSeconds = reacquireSum / score.reacquired;
    return score;
}

TrackerDecisions loadTrackerDecisions(const std::string &path, const Skeleton &skeleton)
{
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open (" + std::strerror(errno) + ")");
    auto document = std::make_unique<JsonDocument>();
    TrackerDecisions decisions;
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        const std::string where = path + ":" + std::to_string(number);
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const Status parsed = document->parse(line.data(), line.size(), where.c_str());
        if (!parsed) throw std::runtime_error(parsed.message());
        const JsonValue root = document->root();
        const JsonValue observed = root.member("observed");
        JsonValue hidden = root.member("completed");
        if (!hidden.exists()) hidden = root.member("frozen");
        if (!observed.isArray() || !hidden.isArray())
            throw std::runtime_error(where + ": a log line needs the arrays \"observed\" and \"completed\" (or "
                                             "\"frozen\"); was it written by eigentrack track --log?");
        std::vector<int> lists[2];
        const JsonValue arrays[2] = {observed, hidden};
        for (int a = 0; a < 2; ++a)
            for (int i = 0; i < arrays[a].size(); ++i) {
                char name[kMaxJointNameLength];
                const Status got = arrays[a][i].getString(name, sizeof(name));
                if (!got) throw std::runtime_error(where + ": " + got.message());
                const int joint = skeleton.find(name);
                if (joint < 0) throw std::runtime_error(where + ": joint '" + name + "' is not in the skeleton");
                lists[a].push_back(joint);
            }
        decisions.observed.push_back(std::move(lists[0]));
        decisions.hidden.push_back(std::move(lists[1]));
    }
    return decisions;
}

DecisionAgreement compareDecisions(const TrackerDecisions &decisions, const OcclusionTruth &occlusion,
                                   const Skeleton &skeleton, const BodyShape &shape,
                                   const OcclusionScoreOptions &options)
{
    const int joints = skeleton.jointCount();
    std::vector<bool> judged(joints, false);
    for (int c = 0; c < shape.count; ++c)
        if (shape.capsules[c].joint >= 0 && shape.capsules[c].joint < joints) judged[shape.capsules[c].joint] = true;
    DecisionAgreement result;
    result.falseHidden.assign(joints, 0);
    result.falseObserved.assign(joints, 0);
    const int frames = std::min(static_cast<int>(decisions.observed.size()), static_cast<int>(occlusion.frames.size()));
    std::vector<bool> subtreeHidden(joints);
    for (int f = 1; f < frames; ++f) {
        // Children come after their parents in a Skeleton.
        for (int j = 0; j < joints; ++j) subtreeHidden[j] = !judged[j] || hiddenFor(occlusion, f, j, options);
        for (int j = joints - 1; j >= 0; --j) {
            const int parent = skeleton.joint(j).parent;
            if (parent >= 0 && judged[j] && !subtreeHidden[j]) subtreeHidden[parent] = false;
        }
        for (int a = 0; a < 2; ++a)
            for (int joint : a == 0 ? decisions.observed[f] : decisions.hidden[f]) {
                if (joint < 0 || joint >= joints || !judged[joint]) continue;
                const bool judgedHidden = a == 1, truthHidden = subtreeHidden[joint];
                ++result.pairs;
                result.agreeing += judgedHidden == truthHidden;
                if (truthHidden) {
                    ++result.truthHidden;
                    result.judgedHidden += judgedHidden;
                } else {
                    ++result.truthVisible;
                    result.judgedVisible += !judgedHidden;
                }
                if (judgedHidden && !truthHidden) ++result.falseHidden[joint];
                if (!judgedHidden && truthHidden) {
                    ++result.falseObserved[joint];
                    // Truth-hidden joints with capsules are listed for one of the reasons.
                    for (const HiddenJoint &h : occlusion.frames[f])
                        if (h.joint == joint && counts(h, options)) {
                            result.falseObservedSelf += h.why == "self";
                            result.falseObservedOccluder += h.why == "occluder";
                            result.falseObservedOutOfFrame += h.why == "out-of-frame";
                            break;
                        }
                }
            }
    }
    return result;
}

}  // namespace eigentrack::host
