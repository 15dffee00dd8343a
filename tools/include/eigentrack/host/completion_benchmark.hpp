#pragma once
// The completion benchmark (`eigentrack complete-bench`,
// docs/completion-benchmark.md): held-out motion capture with body parts
// hidden over gaps, completed by every method of the core and by three
// baselines, scored against the truth.
//
// Protocol. Every clip is at the basis' frame rate. Each mask (a set of
// body parts, body_parts.hpp) hides the posture joints of its parts over
// gaps of G seconds placed through each clip one after the other, each
// preceded and followed by V seconds (1 s) of full visibility: gaps start at
// frames V + k·(G + V) while a gap and the V seconds after it fit in the
// clip. The clips are streamed in order, every frame, through one completer
// per method (fully observed frames included, for the temporal filter and
// for adaptation; the completer is reset before the first clip only).
// On every hidden frame:
//   RMSE  the root mean square, over the hidden frames and hidden joints, of
//         the geodesic angle between the true and the completed rotation;
//   predicted RMSE: what the core's confidence (Completion::variance)
//         predicts for the RMSE, to see whether it is calibrated;
//   MPJPE the mean over the hidden frames of the mean distance, over the
//         points that move with a hidden joint (the joint origins below it
//         and the End Sites of it and below it, among defaultScoredPoints),
//         between the true and the completed pose (true root, core
//         forwardKinematics), in millimetres.
// Baselines: mean (the core's), hold-last (each hidden parameter keeps its
// value of the frame before the gap), linear-interp (the posture vector
// interpolated linearly between the frames before and after the gap; it
// needs the future, a non-causal reference).

#include <iosfwd>
#include <string>
#include <vector>

#include "eigentrack/eigen_basis.hpp"
#include "eigentrack/host/body_parts.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/posture_completion.hpp"

namespace eigentrack::host {

struct BenchmarkClip {
    std::string name;
    Motion motion;  // at the basis' frame rate
};

// One row of the table: how a completion is made.
struct BenchmarkMethod {
    std::string label;       // "temporal+adaptive", "regularised s=0.1", "hold-last", ...
    enum class Kind { Core, HoldLast, LinearInterp } kind = Kind::Core;
    CompletionOptions options;  // for Kind::Core
    // The targets: Temporal rows must reach BenchmarkOptions::
    // temporalTarget × hold-last's MPJPE, Regularised rows must be at least
    // as good as the conditional Gaussian (the regularisedReference row).
    enum class Target { None, Temporal, Regularised } target = Target::None;
};

// The rows of the default table: mean, hold-last, linear-interp, paper,
// least-squares, regularised with shrinkage 0 (the full-covariance
// conditional Gaussian), regularised with the core's default shrinkage
// (when it is not 0), temporal, temporal+adaptive, regularised+adaptive
// (the core's default shrinkage), then regularised with each of
// `shrinkages` (a sweep, without targets). The targets are on temporal,
// temporal+adaptive, regularised+adaptive and the regularised row with the
// core's default shrinkage (which is the conditional Gaussian itself when
// that default is 0).
std::vector<BenchmarkMethod> defaultBenchmarkMethods(const std::vector<double> &shrinkages = {});
// The default rows whose label is in the comma-separated list (labels, or
// kinds: "regularised" selects every regularised row). Throws for an
// unknown name.
std::vector<BenchmarkMethod> selectBenchmarkMethods(const std::vector<BenchmarkMethod> &methods,
                                                    const std::string &names);

struct BenchmarkOptions {
    std::vector<BodyMask> masks = defaultBodyMasks();
    std::vector<double> gapSeconds = {1.0, 3.0};
    double visibleSeconds = 1.0;
    double mmPerUnit = 0.0;  // must be > 0
    std::vector<BenchmarkMethod> methods = defaultBenchmarkMethods();
    // Regularised rows must be at least as good as this one (the conditional Gaussian).
    std::string regularisedReference = "regularised s=0";
    // Temporal rows must reach this share of hold-last's MPJPE.
    double temporalTarget = 0.8;
};

struct BenchmarkRow {
    std::string mask;
    double gapSeconds = 0;
    std::string method;
    int hiddenParameters = 0;  // per hidden frame
    long hiddenFrames = 0;     // over all clips
    double rmseDeg = 0;
    double mpjpeMm = 0;
    double holdLastShare = -1;    // mpjpeMm / hold-last's on the same mask and gap; -1 without a hold-last row
    double microsPerCompletion = -1;  // core methods: mean time of a call on a hidden frame; -1 for baselines
    // Core methods: the RMSE their confidence predicts, sqrt(3·v) for the
    // mean posterior variance v of a parameter (a joint has 3); -1 for baselines.
    double predictedRmseDeg = -1;
    std::string target;           // "" or "<= 0.8 x hold-last (97.1 mm)", ...
    bool hasTarget = false;
    bool pass = false;
};

struct BenchmarkResult {
    int clips = 0;
    long frames = 0;
    double frameRate = 0;
    std::vector<BenchmarkRow> rows;
};

// Runs every mask × gap × method. Throws std::runtime_error when a clip is
// not at the basis' rate, its skeleton lacks a basis joint or a mask's
// parts, or nothing is hidden at all.
BenchmarkResult runCompletionBenchmark(const EigenBasis &basis, const std::vector<BenchmarkClip> &clips,
                                       const BenchmarkOptions &options);

// The result as a markdown table (one row per mask, gap and method) with
// the targets' pass/fail, and as CSV.
void writeBenchmarkMarkdown(std::ostream &out, const BenchmarkResult &result);
void writeBenchmarkCsv(std::ostream &out, const BenchmarkResult &result);

}  // namespace eigentrack::host
