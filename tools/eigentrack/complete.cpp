// eigentrack complete: fills in joints treated as hidden in motion capture
// from the posture eigenbasis, so that completion can be scored without
// images (/work/shared/docs/interfaces.md, docs/completion-benchmark.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "eigentrack/basis_file.hpp"
#include "eigentrack/tracking_setup.hpp"
#include "eigentrack/host/cli.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/posture_data.hpp"

namespace eigentrack::cli {

namespace {

CompletionOptions completionOptions(const host::CommandLine &cl)
{
    CompletionOptions options;
    Expected<CompletionMethod> method = parseCompletionMethod(cl.get("method").c_str());
    if (!method) throw std::runtime_error("--method: " + std::string(method.status().message()));
    options.method = *method;
    if (cl.has("components")) options.components = cl.getInt("components");
    if (cl.has("shrinkage")) options.shrinkage = cl.getDouble("shrinkage");
    if (cl.has("observation-variance")) options.observationVariance = cl.getDouble("observation-variance");
    options.adaptive = cl.flagSet("adaptive");
    options.learnDynamics = !cl.flagSet("basis-dynamics");
    if (options.adaptive && (options.method == CompletionMethod::Paper || options.method == CompletionMethod::LeastSquares))
        throw std::runtime_error("--adaptive works with mean, regularised and temporal, not " + cl.get("method"));
    return options;
}

int run(const host::CommandLine &cl)
{
    const std::string in = cl.get("in"), out = cl.get("out"), basisPath = cl.get("basis");
    if (in.empty()) return host::fail("complete", "--in is required (see --help)");
    if (out.empty()) return host::fail("complete", "--out is required (see --help)");
    const std::vector<std::string> hides = cl.getAll("hide");
    if (hides.empty()) return host::fail("complete", "--hide J1,J2@A-B is required (see --help)");

    const CompletionOptions options = completionOptions(cl);
    host::Motion motion = host::loadMotion(in);

    auto basis = std::make_unique<EigenBasis>();
    // Without --basis: the built-in one that fits the skeleton.
    bool usable = false;
    const char *note = nullptr;
    const Status loaded =
        chooseBasis(basisPath.empty() ? nullptr : basisPath.c_str(), motion.skeleton, *basis, usable, &note);
    if (!loaded) throw std::runtime_error(loaded.message());
    if (!usable) return host::fail("complete", in + ": " + note + " (give --basis)");
    if (cl.has("rate")) {
        const double rate = cl.getDouble("rate");
        if (!(rate > 0)) return host::fail("complete", "--rate must be positive, got " + cl.get("rate"));
        motion = host::resampleMotion(motion, rate);
    }
    std::vector<host::HiddenSpan> spans;
    for (const auto &hide : hides) spans.push_back(host::parseHiddenSpan(hide));

    host::MotionCompletionSummary summary;
    const host::Motion completed = host::completeMotion(motion, in, *basis, spans, options, &summary);
    host::saveMotion(out, completed);
    std::printf("completed     %d of %d frames, %ld parameters, with %s%s\n", summary.completedFrames,
                motion.frameCount(), summary.completedParameters, completionMethodName(options.method),
                options.adaptive ? " (adaptive)" : "");
    std::printf("confidence    posterior standard deviation %.2f deg (mean over the completed frames)\n",
                std::sqrt(summary.meanVariance) * 180.0 / M_PI);
    std::printf("written       %s\n", out.c_str());
    return 0;
}

}  // namespace

int complete(int argc, char **argv)
{
    host::CommandLine cl("complete",
                         "Treats joints of a BVH motion as hidden over frame ranges and fills them in from the\n"
                         "posture eigenbasis, frame by frame in order (the temporal method uses only the past).\n"
                         "The hidden joints' values in --in never reach the completion.");
    cl.option("in", "motion whose --hide joints are to be treated as hidden (BVH)")
        .option("hide", "J1,J2,...@A-B: joints hidden over frames A..B inclusive, from 0; repeatable")
        .option("method", "mean | paper | least-squares | regularised | temporal", "temporal")
        .option("basis", "trained eigenbasis (.etb; default: the built-in basis that fits the skeleton, CMU 131 or Bandai dataset 1)")
        .option("out", "the completed motion (BVH, the skeleton of --in)")
        .flag("adaptive", "also learn the person's own statistics from the fully observed frames")
        .flag("basis-dynamics", "temporal: keep the basis' dynamics instead of learning the person's")
        .option("components", "l for paper and least-squares (default: the basis' own)")
        .option("shrinkage", "regularised: shrink the covariance towards its diagonal by this share (0..1)")
        .option("observation-variance", "temporal: variance of an observed parameter (rad^2)")
        .option("rate", "resample --in to this frame rate first (the temporal method needs the basis' rate); "
                        "--hide frames then count at this rate");
    if (!cl.parse(argc, argv)) return cl.helpShown() ? 0 : 2;
    try {
        return run(cl);
    } catch (const std::exception &e) {
        return host::fail("complete", e.what());
    }
}

}  // namespace eigentrack::cli
