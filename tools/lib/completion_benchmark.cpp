#include "eigentrack/host/completion_benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "eigentrack/host/evaluation.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/pose.hpp"

namespace eigentrack::host {

namespace {

constexpr double kDegreesPerRadian = 180.0 / M_PI;

std::string formatShrinkage(double s)
{
    std::ostringstream out;
    out << s;
    return out.str();
}

BenchmarkMethod coreMethod(const std::string &label, CompletionMethod method, double shrinkage = -1.0,
                           bool adaptive = false)
{
    BenchmarkMethod row;
    row.label = label;
    row.kind = BenchmarkMethod::Kind::Core;
    row.options.method = method;
    if (shrinkage >= 0.0) row.options.shrinkage = shrinkage;
    row.options.adaptive = adaptive;
    return row;
}

// The truth of one clip, computed once for every mask, gap and method.
struct ClipTruth {
    const BenchmarkClip *clip = nullptr;
    PostureLayout layout;
    std::vector<PostureVector> postures;
    std::vector<std::vector<Eigen::Vector3d>> points;  // per frame, per scored point, world
};

struct MaskSetup {
    std::vector<int> hiddenJoints;    // skeleton joints, posture joints only
    std::vector<int> hiddenPosture;   // their posture joint indices
    PostureMask mask;
    int hiddenParameters = 0;
    std::vector<int> points;          // indices into defaultScoredPoints that move with them
};

struct Gap {
    int start = 0;
    int length = 0;
};

std::vector<Gap> gapsOf(int frames, int gap, int visible)
{
    std::vector<Gap> gaps;
    for (int start = visible; start + gap + visible <= frames; start += gap + visible) gaps.push_back({start, gap});
    return gaps;
}

Eigen::Vector3d pointPosition(const ScoredPoint &point, const Skeleton &skeleton, const WorldPose &world)
{
    const RigidTransform &frame = world.joint[point.joint];
    return point.endSite ? frame.apply(skeleton.joint(point.joint).endSite) : frame.t;
}

double geodesicAngle(const Eigen::Quaterniond &a, const Eigen::Quaterniond &b)
{
    const Eigen::Quaterniond d = a.conjugate() * b;
    return 2.0 * std::atan2(d.vec().norm(), std::fabs(d.w()));
}

MaskSetup setupMask(const BodyMask &mask, const Skeleton &skeleton, const PostureLayout &layout,
                    const std::vector<ScoredPoint> &scored)
{
    MaskSetup setup;
    setup.mask = PostureMask::all(layout.size());
    for (int j : bodyMaskJoints(skeleton, mask)) {
        const int offset = layout.offsetOf(j);
        if (offset < 0) continue;  // fixed (fingers, toes): it keeps its true value
        setup.hiddenJoints.push_back(j);
        setup.hiddenPosture.push_back(offset / 3);
        for (int k = 0; k < 3; ++k) setup.mask.observed[offset + k] = false;
    }
    if (setup.hiddenJoints.empty())
        throw std::runtime_error("mask " + mask.name + " hides no posture joint of the basis");
    setup.hiddenParameters = 3 * static_cast<int>(setup.hiddenJoints.size());
    for (std::size_t p = 0; p < scored.size(); ++p) {
        bool moves = false;
        for (int h : setup.hiddenJoints)
            if (skeleton.isAncestorOrSelf(h, scored[p].joint) && (scored[p].endSite || h != scored[p].joint))
                moves = true;
        if (moves) setup.points.push_back(static_cast<int>(p));
    }
    return setup;
}

struct Score {
    double angleSquares = 0;
    long angles = 0;
    double frameMpjpe = 0;
    long frames = 0;
    double micros = 0;
    long calls = 0;
    double variance = 0;  // sum of the core's mean posterior variance over the calls
};

void scoreFrame(const ClipTruth &truth, int frame, const MaskSetup &setup, const PostureVector &completed,
                const std::vector<ScoredPoint> &scored, double mmPerUnit, Score &score)
{
    const Skeleton &skeleton = truth.clip->motion.skeleton;
    Pose pose;
    poseFromChannels(skeleton, truth.clip->motion.frames[static_cast<std::size_t>(frame)].data(), pose);
    Pose estimate = pose;
    truth.layout.applyPosture(completed, estimate);
    for (int j : setup.hiddenJoints) {
        const double angle = geodesicAngle(pose.rotation[j], estimate.rotation[j]);
        score.angleSquares += angle * angle;
        ++score.angles;
    }
    auto world = std::make_unique<WorldPose>();
    forwardKinematics(skeleton, estimate, *world);
    double sum = 0;
    for (int p : setup.points) {
        const Eigen::Vector3d position = pointPosition(scored[static_cast<std::size_t>(p)], skeleton, *world);
        sum += (position - truth.points[static_cast<std::size_t>(frame)][static_cast<std::size_t>(p)]).norm();
    }
    score.frameMpjpe += setup.points.empty() ? 0.0 : mmPerUnit * sum / static_cast<double>(setup.points.size());
    ++score.frames;
}

bool streamsEveryFrame(const BenchmarkMethod &method)
{
    return method.kind == BenchmarkMethod::Kind::Core &&
           (method.options.method == CompletionMethod::Temporal || method.options.adaptive);
}

void runMethod(const EigenBasis &basis, const std::vector<ClipTruth> &truths, const std::vector<MaskSetup> &setups,
               const std::vector<std::vector<Gap>> &gaps, const BenchmarkMethod &method,
               const std::vector<ScoredPoint> &scored, double mmPerUnit, PostureCompleter &completer, Score &score)
{
    if (method.kind == BenchmarkMethod::Kind::Core) {
        const Status status = completer.configure(basis, method.options);
        if (!status) throw std::runtime_error(method.label + ": " + status.message());
    }
    const double dt = 1.0 / basis.frameRate();
    const double garbage = std::numeric_limits<double>::quiet_NaN();
    const int m = basis.size();
    PostureVector x;
    for (std::size_t c = 0; c < truths.size(); ++c) {
        const ClipTruth &truth = truths[c];
        const MaskSetup &setup = setups[c];
        const int frames = static_cast<int>(truth.postures.size());
        std::vector<char> hidden(static_cast<std::size_t>(frames), 0);
        std::vector<int> gapOf(static_cast<std::size_t>(frames), -1);
        for (std::size_t g = 0; g < gaps[c].size(); ++g)
            for (int f = gaps[c][g].start; f < gaps[c][g].start + gaps[c][g].length; ++f) {
                hidden[static_cast<std::size_t>(f)] = 1;
                gapOf[static_cast<std::size_t>(f)] = static_cast<int>(g);
            }
        const bool everyFrame = streamsEveryFrame(method);
        for (int f = 0; f < frames; ++f) {
            const bool isHidden = hidden[static_cast<std::size_t>(f)] != 0;
            if (!isHidden && !everyFrame) continue;
            x = truth.postures[static_cast<std::size_t>(f)];
            if (method.kind == BenchmarkMethod::Kind::Core) {
                const PostureMask all = PostureMask::all(m);
                const PostureMask &mask = isHidden ? setup.mask : all;
                if (isHidden)
                    for (int i = 0; i < m; ++i)
                        if (!mask.observed[i]) x[i] = garbage;
                const auto begin = std::chrono::steady_clock::now();
                Expected<Completion> completion = completer.complete(x, mask, dt);
                const auto end = std::chrono::steady_clock::now();
                if (!completion)
                    throw std::runtime_error(method.label + ": " + truth.clip->name + ": frame " + std::to_string(f) +
                                             ": " + completion.status().message());
                if (!isHidden) continue;
                score.micros += std::chrono::duration<double, std::micro>(end - begin).count();
                score.variance += completion->variance;
                ++score.calls;
                if (!x.allFinite())
                    throw std::runtime_error(method.label + ": " + truth.clip->name + ": frame " + std::to_string(f) +
                                             ": a hidden value was left unset");
            } else {
                const Gap &gap = gaps[c][static_cast<std::size_t>(gapOf[static_cast<std::size_t>(f)])];
                const PostureVector &before = truth.postures[static_cast<std::size_t>(gap.start - 1)];
                const PostureVector &after = truth.postures[static_cast<std::size_t>(gap.start + gap.length)];
                const double share = static_cast<double>(f - gap.start + 1) / static_cast<double>(gap.length + 1);
                for (int i = 0; i < m; ++i) {
                    if (setup.mask.observed[i]) continue;
                    x[i] = method.kind == BenchmarkMethod::Kind::HoldLast ? before[i]
                                                                          : before[i] + share * (after[i] - before[i]);
                }
            }
            scoreFrame(truth, f, setup, x, scored, mmPerUnit, score);
        }
    }
}

std::string formatNumber(double value, int decimals)
{
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
    return text;
}

}  // namespace

std::vector<BenchmarkMethod> defaultBenchmarkMethods(const std::vector<double> &shrinkages)
{
    std::vector<BenchmarkMethod> methods;
    methods.push_back(coreMethod("mean", CompletionMethod::Mean));
    BenchmarkMethod hold;
    hold.label = "hold-last";
    hold.kind = BenchmarkMethod::Kind::HoldLast;
    methods.push_back(hold);
    BenchmarkMethod linear;
    linear.label = "linear-interp";
    linear.kind = BenchmarkMethod::Kind::LinearInterp;
    methods.push_back(linear);
    methods.push_back(coreMethod("paper", CompletionMethod::Paper));
    methods.push_back(coreMethod("least-squares", CompletionMethod::LeastSquares));
    methods.push_back(coreMethod("regularised s=0", CompletionMethod::Regularised, 0.0));
    const double coreDefault = CompletionOptions{}.shrinkage;
    if (coreDefault > 0.0)
        methods.push_back(coreMethod("regularised s=" + formatShrinkage(coreDefault), CompletionMethod::Regularised,
                                     coreDefault));
    methods.back().target = BenchmarkMethod::Target::Regularised;
    methods.push_back(coreMethod("temporal", CompletionMethod::Temporal));
    methods.back().target = BenchmarkMethod::Target::Temporal;
    // The temporal filter with the basis' dynamics only: what learning the
    // person's dynamics adds (no target; the default above carries it).
    methods.push_back(coreMethod("temporal (basis dynamics)", CompletionMethod::Temporal));
    methods.back().options.learnDynamics = false;
    methods.push_back(coreMethod("temporal+adaptive", CompletionMethod::Temporal, -1.0, true));
    methods.back().target = BenchmarkMethod::Target::Temporal;
    methods.push_back(coreMethod("regularised+adaptive", CompletionMethod::Regularised, -1.0, true));
    methods.back().target = BenchmarkMethod::Target::Regularised;
    std::vector<double> sweep;
    for (double s : shrinkages)
        if (s > 0.0 && s != coreDefault && std::find(sweep.begin(), sweep.end(), s) == sweep.end()) sweep.push_back(s);
    for (double s : sweep)
        methods.push_back(coreMethod("regularised s=" + formatShrinkage(s), CompletionMethod::Regularised, s));
    return methods;
}

std::vector<BenchmarkMethod> selectBenchmarkMethods(const std::vector<BenchmarkMethod> &methods,
                                                    const std::string &names)
{
    std::vector<BenchmarkMethod> selected;
    std::stringstream in(names);
    std::string name;
    while (std::getline(in, name, ',')) {
        if (name.empty()) continue;
        bool found = false;
        for (const BenchmarkMethod &method : methods) {
            const bool kindMatches = method.label.rfind(name + " s=", 0) == 0;
            if (method.label != name && !kindMatches) continue;
            found = true;
            bool already = false;
            for (const auto &s : selected) already = already || s.label == method.label;
            if (!already) selected.push_back(method);
        }
        if (!found) {
            std::string known;
            for (const auto &method : methods) known += (known.empty() ? "" : ", ") + method.label;
            throw std::runtime_error("unknown benchmark method '" + name + "' (known: " + known + ")");
        }
    }
    return selected;
}

BenchmarkResult runCompletionBenchmark(const EigenBasis &basis, const std::vector<BenchmarkClip> &clips,
                                       const BenchmarkOptions &options)
{
    if (clips.empty()) throw std::runtime_error("no clips to benchmark");
    if (!(options.mmPerUnit > 0)) throw std::runtime_error("the benchmark needs a positive mm per unit");
    const double rate = basis.frameRate();
    BenchmarkResult result;
    result.clips = static_cast<int>(clips.size());
    result.frameRate = rate;

    const Skeleton &skeleton = clips.front().motion.skeleton;
    const std::vector<ScoredPoint> scored = defaultScoredPoints(skeleton);
    std::vector<ClipTruth> truths(clips.size());
    for (std::size_t c = 0; c < clips.size(); ++c) {
        const Motion &motion = clips[c].motion;
        if (std::fabs(motion.fps() - rate) > 1e-6 * rate)
            throw std::runtime_error(clips[c].name + ": is at " + formatNumber(motion.fps(), 3) +
                                     " frames/s, the basis at " + formatNumber(rate, 3) + " (resample it)");
        try {
            checkSameSkeleton(skeleton, motion.skeleton);
        } catch (const std::runtime_error &e) {
            throw std::runtime_error(clips[c].name + ": not the skeleton of " + clips.front().name + ": " + e.what());
        }
        Expected<PostureLayout> layout = basis.layoutFor(motion.skeleton);
        if (!layout) throw std::runtime_error(clips[c].name + ": " + layout.status().message());
        ClipTruth &truth = truths[c];
        truth.clip = &clips[c];
        truth.layout = *layout;
        Pose pose;
        auto world = std::make_unique<WorldPose>();
        for (const auto &frame : motion.frames) {
            poseFromChannels(motion.skeleton, frame.data(), pose);
            PostureVector x;
            truth.layout.postureFromPose(pose, x);
            truth.postures.push_back(x);
            forwardKinematics(motion.skeleton, pose, *world);
            std::vector<Eigen::Vector3d> positions;
            for (const ScoredPoint &point : scored) positions.push_back(pointPosition(point, motion.skeleton, *world));
            truth.points.push_back(std::move(positions));
        }
        result.frames += motion.frameCount();
    }

    auto completer = std::make_unique<PostureCompleter>();
    for (const BodyMask &mask : options.masks) {
        std::vector<MaskSetup> setups;
        for (const ClipTruth &truth : truths) setups.push_back(setupMask(mask, skeleton, truth.layout, scored));
        for (double gapSeconds : options.gapSeconds) {
            const int gap = static_cast<int>(std::lround(gapSeconds * rate));
            const int visible = static_cast<int>(std::lround(options.visibleSeconds * rate));
            if (gap < 1 || visible < 1) throw std::runtime_error("gaps and visible stretches need at least one frame");
            std::vector<std::vector<Gap>> gaps;
            long hiddenFrames = 0;
            for (const ClipTruth &truth : truths) {
                gaps.push_back(gapsOf(static_cast<int>(truth.postures.size()), gap, visible));
                for (const Gap &g : gaps.back()) hiddenFrames += g.length;
            }
            if (hiddenFrames == 0)
                throw std::runtime_error("no clip is long enough for a gap of " + formatNumber(gapSeconds, 2) +
                                         " s with " + formatNumber(options.visibleSeconds, 2) + " s visible around it");
            const std::size_t firstRow = result.rows.size();
            for (const BenchmarkMethod &method : options.methods) {
                Score score;
                runMethod(basis, truths, setups, gaps, method, scored, options.mmPerUnit, *completer, score);
                BenchmarkRow row;
                row.mask = mask.name;
                row.gapSeconds = gapSeconds;
                row.method = method.label;
                row.hiddenParameters = setups.front().hiddenParameters;
                row.hiddenFrames = score.frames;
                row.rmseDeg = score.angles ? kDegreesPerRadian * std::sqrt(score.angleSquares / score.angles) : 0.0;
                row.mpjpeMm = score.frames ? score.frameMpjpe / score.frames : 0.0;
                row.microsPerCompletion = score.calls ? score.micros / score.calls : -1.0;
                row.predictedRmseDeg =
                    score.calls ? kDegreesPerRadian * std::sqrt(3.0 * std::max(0.0, score.variance / score.calls)) : -1.0;
                result.rows.push_back(row);
            }
            // Shares and targets, against the rows of this mask and gap.
            const BenchmarkRow *holdLast = nullptr, *reference = nullptr;
            for (std::size_t r = firstRow; r < result.rows.size(); ++r) {
                if (result.rows[r].method == "hold-last") holdLast = &result.rows[r];
                if (result.rows[r].method == options.regularisedReference) reference = &result.rows[r];
            }
            for (std::size_t r = firstRow; r < result.rows.size(); ++r) {
                BenchmarkRow &row = result.rows[r];
                const BenchmarkMethod::Target target = options.methods[r - firstRow].target;
                if (holdLast && holdLast->mpjpeMm > 0) row.holdLastShare = row.mpjpeMm / holdLast->mpjpeMm;
                if (holdLast && target == BenchmarkMethod::Target::Temporal) {
                    const double limit = options.temporalTarget * holdLast->mpjpeMm;
                    row.hasTarget = true;
                    row.pass = row.mpjpeMm <= limit;
                    row.target = "<= " + formatNumber(options.temporalTarget, 2) + " x hold-last (" +
                                 formatNumber(limit, 1) + " mm)";
                } else if (reference && target == BenchmarkMethod::Target::Regularised) {
                    row.hasTarget = true;
                    row.pass = row.mpjpeMm <= reference->mpjpeMm * (1.0 + 1e-12);
                    row.target = &row == reference ? "= the conditional Gaussian (s=0)"
                                                   : "<= " + reference->method + " (" +
                                                         formatNumber(reference->mpjpeMm, 1) + " mm)";
                }
            }
        }
    }
    return result;
}

void writeBenchmarkMarkdown(std::ostream &out, const BenchmarkResult &result)
{
    out << "| mask | gap (s) | method | hidden params | RMSE (deg) | predicted RMSE (deg) | MPJPE (mm) | vs hold-last | "
           "us/completion | target | |\n";
    out << "| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |\n";
    for (const BenchmarkRow &row : result.rows) {
        out << "| " << row.mask << " | " << formatNumber(row.gapSeconds, 0) << " | " << row.method << " | "
            << row.hiddenParameters << " | " << formatNumber(row.rmseDeg, 2) << " | "
            << (row.predictedRmseDeg >= 0 ? formatNumber(row.predictedRmseDeg, 2) : std::string("-")) << " | "
            << formatNumber(row.mpjpeMm, 1)
            << " | " << (row.holdLastShare >= 0 ? formatNumber(row.holdLastShare, 2) : std::string("-")) << " | "
            << (row.microsPerCompletion >= 0 ? formatNumber(row.microsPerCompletion, 1) : std::string("-")) << " | "
            << row.target << " | " << (row.hasTarget ? (row.pass ? "pass" : "FAIL") : "") << " |\n";
    }
}

void writeBenchmarkCsv(std::ostream &out, const BenchmarkResult &result)
{
    out << "mask,gap_s,method,hidden_parameters,hidden_frames,rmse_deg,predicted_rmse_deg,mpjpe_mm,hold_last_share,"
           "us_per_completion,target,pass\n";
    for (const BenchmarkRow &row : result.rows) {
        out << row.mask << "," << row.gapSeconds << "," << row.method << "," << row.hiddenParameters << ","
            << row.hiddenFrames << "," << formatNumber(row.rmseDeg, 6) << ","
            << (row.predictedRmseDeg >= 0 ? formatNumber(row.predictedRmseDeg, 6) : std::string("")) << ","
            << formatNumber(row.mpjpeMm, 6) << ","
            << (row.holdLastShare >= 0 ? formatNumber(row.holdLastShare, 6) : std::string("")) << ","
            << (row.microsPerCompletion >= 0 ? formatNumber(row.microsPerCompletion, 3) : std::string("")) << ",\""
            << row.target << "\"," << (row.hasTarget ? (row.pass ? "pass" : "fail") : "") << "\n";
    }
}

}  // namespace eigentrack::host
