// eigentrack eval: score tracked motion against the truth (docs/evaluation.md).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "commands.hpp"
#include "eigentrack/host/cli.hpp"
#include "eigentrack/host/evaluation.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/occlusion_score.hpp"
#include "eigentrack/host/plot.hpp"
#include "eigentrack/shape.hpp"

namespace eigentrack::cli {

namespace {

namespace fs = std::filesystem;

constexpr int kWorstJointsShown = 5;

std::vector<std::string> splitNames(const std::string &list)
{
    std::vector<std::string> names;
    std::stringstream in(list);
    std::string name;
    while (std::getline(in, name, ',')) {
        const auto begin = name.find_first_not_of(" \t");
        if (begin == std::string::npos) continue;
        names.push_back(name.substr(begin, name.find_last_not_of(" \t") - begin + 1));
    }
    return names;
}

int parseFrameIndex(const std::string &text, const std::string &range)
{
    char *end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || value < 0 || value > 1000000000)
        throw std::runtime_error("--frames expects A-B, A- or A (frame indices from 0), got '" + range + "'");
    return static_cast<int>(value);
}

// "A-B" (inclusive), "A-" (to the end) or "A" (one frame).
void parseFrameRange(const std::string &range, host::EvaluationOptions &options)
{
    const auto dash = range.find('-');
    if (dash == std::string::npos) {
        options.firstFrame = options.lastFrame = parseFrameIndex(range, range);
        return;
    }
    options.firstFrame = parseFrameIndex(range.substr(0, dash), range);
    const std::string last = range.substr(dash + 1);
    options.lastFrame = last.empty() ? -1 : parseFrameIndex(last, range);
}

struct Scale {
    double mmPerUnit = 0;
    std::string source;
};

Scale resolveScale(const host::CommandLine &cl, const std::string &shapePath, const Skeleton &skeleton)
{
    if (cl.has("mm-per-unit")) {
        const double mm = cl.getDouble("mm-per-unit");
        if (!(mm > 0)) throw std::runtime_error("--mm-per-unit must be positive, got " + cl.get("mm-per-unit"));
        return {mm, "--mm-per-unit"};
    }
    if (!shapePath.empty()) {
        Expected<BodyShape> shape = loadShape(shapePath.c_str(), skeleton);
        if (!shape) throw std::runtime_error(shape.status().message());
        return {shape->mmPerUnit, shapePath};
    }
    return {estimateMmPerUnit(skeleton), "estimated from the skeleton's height"};
}

void writeFileWith(const std::string &path, void (*write)(std::ostream &, const host::Evaluation &),
                   const host::Evaluation &evaluation)
{
    std::ofstream out(path);
    if (!out) throw std::runtime_error("cannot write " + path);
    write(out, evaluation);
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path);
}

void plotErrors(const std::string &pngPath, const host::Evaluation &evaluation, const std::string &trackedPath)
{
    host::PlotSeries mpjpe{"MPJPE (mm)", {}, {}, false}, angle{"mean global angle error (deg)", {}, {}, true};
    for (const host::FrameErrors &e : evaluation.frames) {
        mpjpe.x.push_back(e.time);
        mpjpe.y.push_back(e.mpjpeMm);
        angle.x.push_back(e.time);
        angle.y.push_back(e.meanGlobalAngleDeg);
    }
    std::vector<host::PlotSeries> series{mpjpe};
    if (!evaluation.angleJoints.empty()) series.push_back(angle);
    host::plotLines(pngPath, "tracking error of " + fs::path(trackedPath).filename().string(), "time (s)",
                    "MPJPE (mm)", series);
}

void printSummary(const host::Evaluation &evaluation, const Scale &scale)
{
    const host::FrameErrors &first = evaluation.frames.front(), &last = evaluation.frames.back();
    std::printf("frames        %zu (%d-%d), %zu points, %zu joints scored for rotation\n", evaluation.frames.size(),
                first.frame, last.frame, evaluation.points.size(), evaluation.angleJoints.size());
    std::printf("scale         %.4g mm per unit (%s)\n", scale.mmPerUnit, scale.source.c_str());
    const host::ErrorStatistics &m = evaluation.mpjpeMm;
    std::printf("MPJPE         mean %.2f  median %.2f  p95 %.2f  max %.2f mm\n", m.mean, m.median, m.p95, m.max);
    const host::ErrorStatistics &r = evaluation.rootAlignedMpjpeMm;
    std::printf("root-aligned  mean %.2f  median %.2f  p95 %.2f  max %.2f mm\n", r.mean, r.median, r.p95, r.max);
    std::printf("angle error   global mean %.2f deg, local mean %.2f deg\n", evaluation.globalAngleDeg.mean,
                evaluation.localAngleDeg.mean);
    std::printf("worst joints  (mean position error)\n");
    for (int i : host::worstPoints(evaluation, kWorstJointsShown))
        std::printf("  %-24s %8.2f mm\n", evaluation.points[i].name.c_str(), evaluation.pointMeanMm[i]);
}

void printOcclusion(const host::CommandLine &cl, const host::Evaluation &evaluation, const Skeleton &skeleton,
                    const std::string &shapePath)
{
    if (evaluation.frames.empty() || evaluation.frames.front().frame != 0)
        throw std::runtime_error("--occlusion scores from frame 0: leave out --frames");
    const host::OcclusionTruth occlusion = host::loadOcclusion(cl.get("occlusion"), skeleton);
    host::OcclusionScoreOptions options;
    options.reasons = splitNames(cl.get("hidden-why"));
    for (const std::string &why : options.reasons)
        if (why != "self" && why != "occluder" && why != "out-of-frame")
            throw std::runtime_error("--hidden-why takes self, occluder and out-of-frame, not '" + why + "'");
    if (cl.has("reacquired-mm")) {
        options.reacquiredMm = cl.getDouble("reacquired-mm");
        if (!(options.reacquiredMm > 0))
            throw std::runtime_error("--reacquired-mm must be positive, got " + cl.get("reacquired-mm"));
    }
    const host::OcclusionScore s = host::scoreOcclusion(evaluation, occlusion, options);
    std::printf("hidden        %d point-frames, MPJPE %.2f mm, root-aligned %.2f mm\n", s.hiddenPairs,
                s.hiddenMpjpeMm, s.hiddenRootAlignedMm);
    std::printf("visible       %d point-frames, MPJPE %.2f mm, root-aligned %.2f mm\n", s.visiblePairs,
                s.visibleMpjpeMm, s.visibleRootAlignedMm);
    std::printf("reacquired    %d of %d episodes within %.0f mm, mean %.2f s, max %.2f s\n", s.reacquired, s.episodes,
                options.reacquiredMm, s.meanReacquireSeconds, s.maxReacquireSeconds);
    if (!cl.has("decisions")) return;
    if (shapePath.empty()) throw std::runtime_error("--decisions needs the capsules: give --shape or --sequence");
    Expected<BodyShape> shape = loadShape(shapePath.c_str(), skeleton);
    if (!shape) throw std::runtime_error(shape.status().message());
    const host::DecisionAgreement d =
        host::compareDecisions(host::loadTrackerDecisions(cl.get("decisions"), skeleton), occlusion, skeleton,
                               *shape, options);
    std::printf("decisions     %.1f%% agree over %d joint-frames; hidden judged hidden %d of %d, visible judged "
                "observed %d of %d\n",
                100.0 * d.agreement(), d.pairs, d.judgedHidden, d.truthHidden, d.judgedVisible, d.truthVisible);
    std::printf("  observed while hidden %d (self %d, occluder %d, out-of-frame %d), hidden while visible %d\n",
                d.truthHidden - d.judgedHidden, d.falseObservedSelf, d.falseObservedOccluder,
                d.falseObservedOutOfFrame, d.truthVisible - d.judgedVisible);
    // The joints with the most disagreements, worst first.
    std::vector<int> order;
    for (int j = 0; j < skeleton.jointCount(); ++j)
        if (d.falseObserved[j] + d.falseHidden[j] > 0) order.push_back(j);
    std::stable_sort(order.begin(), order.end(), [&d](int a, int b) {
        return d.falseObserved[a] + d.falseHidden[a] > d.falseObserved[b] + d.falseHidden[b];
    });
    if (order.size() > 6) order.resize(6);
    for (int j : order)
        std::printf("  %-26s observed while hidden %4d, hidden while visible %4d\n", skeleton.joint(j).name,
                    d.falseObserved[j], d.falseHidden[j]);
}

int run(const host::CommandLine &cl)
{
    const std::string sequence = cl.get("sequence");
    std::string truthPath = cl.get("truth");
    std::string shapePath = cl.get("shape");
    if (!sequence.empty()) {
        if (!fs::is_directory(sequence)) return host::fail("eval", "--sequence " + sequence + " is not a folder");
        if (truthPath.empty()) truthPath = (fs::path(sequence) / "truth.bvh").string();
        const fs::path sequenceShape = fs::path(sequence) / "shape.json";
        if (shapePath.empty() && fs::exists(sequenceShape)) shapePath = sequenceShape.string();
    }
    if (truthPath.empty()) return host::fail("eval", "--truth (or --sequence) is required (see --help)");
    const std::string trackedPath = cl.get("tracked");
    if (trackedPath.empty()) return host::fail("eval", "--tracked is required (see --help)");

    const host::Motion truth = host::loadMotion(truthPath);
    const host::Motion tracked = host::loadMotion(trackedPath);

    host::EvaluationOptions options;
    options.joints = splitNames(cl.get("joints"));
    options.exclude = splitNames(cl.get("exclude"));
    if (cl.has("frames")) parseFrameRange(cl.get("frames"), options);
    options.allowLengthMismatch = cl.flagSet("allow-length-mismatch");
    host::checkSameSkeleton(truth.skeleton, tracked.skeleton);
    if (truth.frames.size() != tracked.frames.size() && !options.allowLengthMismatch)
        return host::fail("eval", truthPath + " has " + std::to_string(truth.frames.size()) + " frames, " +
                                      trackedPath + " " + std::to_string(tracked.frames.size()) +
                                      " (--allow-length-mismatch scores the common prefix)");
    const Scale scale = resolveScale(cl, shapePath, truth.skeleton);
    options.mmPerUnit = scale.mmPerUnit;

    const host::Evaluation evaluation = host::evaluate(truth, tracked, options);
    if (evaluation.lengthMismatch)
        std::fprintf(stderr, "eigentrack eval: warning: %s has %d frames, %s %d; scoring the first %d only\n",
                     truthPath.c_str(), evaluation.truthFrameCount, trackedPath.c_str(),
                     evaluation.trackedFrameCount, std::min(evaluation.truthFrameCount, evaluation.trackedFrameCount));

    if (cl.has("csv")) writeFileWith(cl.get("csv"), host::writeErrorsCsv, evaluation);
    if (cl.has("json")) writeFileWith(cl.get("json"), host::writeSummaryJson, evaluation);
    if (cl.has("plot")) plotErrors(cl.get("plot"), evaluation, trackedPath);
    printSummary(evaluation, scale);
    if (cl.has("occlusion")) printOcclusion(cl, evaluation, truth.skeleton, shapePath);
    return 0;
}

}  // namespace

int eval(int argc, char **argv)
{
    host::CommandLine cl("eval",
                         "Scores tracked motion against the ground truth frame by frame: joint position errors\n"
                         "(mm) and joint rotation errors (degrees); see docs/evaluation.md.");
    cl.option("truth", "ground-truth motion (BVH)")
        .option("tracked", "tracked motion (BVH on the same skeleton)")
        .option("sequence", "ground-truth sequence folder: its truth.bvh and shape.json")
        .option("shape", "shape.json giving the millimetres per unit")
        .option("mm-per-unit", "millimetres per skeleton unit (default: shape.json, else estimated)")
        .option("csv", "write per-frame errors to this CSV file")
        .option("plot", "write a PNG of the error over time (needs gnuplot)")
        .option("json", "write the summary to this JSON file")
        .option("joints", "score only these comma-separated joints (<joint>_end for an End Site)")
        .option("exclude", "leave out these comma-separated joints")
        .option("frames", "score frames A-B only (inclusive, from 0; also A- and A)")
        .flag("allow-length-mismatch", "score the common prefix when the frame counts differ")
        .option("occlusion", "occlusion.json: also score the hidden and the visible joints, and reacquisition")
        .option("hidden-why", "with --occlusion: the reasons that count as hidden (self,occluder,out-of-frame; default all)")
        .option("reacquired-mm", "with --occlusion: error a reappearing joint must get back within (default 30)")
        .option("decisions", "with --occlusion: a track --log file whose observed/completed lists are scored");
    if (!cl.parse(argc, argv)) return cl.helpShown() ? 0 : 2;
    try {
        return run(cl);
    } catch (const std::exception &e) {
        return host::fail("eval", e.what());
    }
}

}  // namespace eigentrack::cli
