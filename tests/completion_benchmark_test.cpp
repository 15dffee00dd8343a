// The completion benchmark (completion_benchmark.hpp) on a tiny synthetic
// clip whose hold-last and linear-interpolation errors are known in closed
// form.
#include "eigentrack/host/completion_benchmark.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include "eigentrack/host/posture_data.hpp"
#include "test_data.hpp"

namespace eigentrack {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kFrames = 150;     // 5 s at 30 frames/s
constexpr double kCurve = 0.004;  // the left shoulder turns θ(t) = kCurve·t² degrees about its z axis at frame t
constexpr double kMmPerUnit = 10.0;

// Every joint but the left arm sways; the left shoulder turns about its own
// z axis (which its children's offsets, along x, are perpendicular to) and
// the left elbow stays straight.
std::string syntheticClip()
{
    std::ostringstream bvh;
    const char *rotations = "CHANNELS 3 Zrotation Xrotation Yrotation\n";
    bvh << "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
           "Yrotation\n"
        << "JOINT Chest\n{\nOFFSET 0 10 0\n" << rotations
        << "JOINT Neck\n{\nOFFSET 0 10 0\n" << rotations << "JOINT Head\n{\nOFFSET 0 5 0\n" << rotations
        << "End Site\n{\nOFFSET 0 5 0\n}\n}\n}\n"
        << "JOINT LeftShoulder\n{\nOFFSET 5 8 0\n" << rotations << "JOINT LeftElbow\n{\nOFFSET 10 0 0\n" << rotations
        << "End Site\n{\nOFFSET 10 0 0\n}\n}\n}\n"
        << "JOINT RightShoulder\n{\nOFFSET -5 8 0\n" << rotations << "JOINT RightElbow\n{\nOFFSET -10 0 0\n"
        << rotations << "End Site\n{\nOFFSET -10 0 0\n}\n}\n}\n}\n"
        << "JOINT LeftHip\n{\nOFFSET 3 -2 0\n" << rotations << "JOINT LeftKnee\n{\nOFFSET 0 -20 0\n" << rotations
        << "End Site\n{\nOFFSET 0 -20 0\n}\n}\n}\n"
        << "JOINT RightHip\n{\nOFFSET -3 -2 0\n" << rotations << "JOINT RightKnee\n{\nOFFSET 0 -20 0\n" << rotations
        << "End Site\n{\nOFFSET 0 -20 0\n}\n}\n}\n}\n";
    bvh << "MOTION\nFrames: " << kFrames << "\nFrame Time: 0.0333333\n";
    for (int t = 0; t < kFrames; ++t) {
        const double a = 0.21 * t, b = 0.13 * t + 1.0, c = 0.07 * t + 2.0;
        bvh << 0.1 * t << " 90 0 " << 5 * std::sin(a) << " " << 3 * std::sin(b) << " " << 10 * std::sin(c);  // Hips
        bvh << " " << 4 * std::sin(b) << " " << 6 * std::sin(a) << " " << 2 * std::sin(c);                 // Chest
        bvh << " " << 7 * std::sin(c) << " " << 3 * std::sin(a) << " " << 5 * std::sin(b);                 // Neck
        bvh << " " << 2 * std::sin(a + c) << " " << 8 * std::sin(b) << " " << 4 * std::sin(c);             // Head
        bvh << " " << kCurve * t * t << " 0 0";                                                             // LeftShoulder
        bvh << " 0 0 0";                                                                                    // LeftElbow
        bvh << " " << 20 * std::sin(a) << " " << 10 * std::sin(b) << " " << 5 * std::sin(c);               // RightShoulder
        bvh << " " << 30 * std::sin(b) << " " << 4 * std::sin(c) << " " << 3 * std::sin(a);                // RightElbow
        bvh << " " << 25 * std::sin(c) << " " << 6 * std::sin(a) << " " << 2 * std::sin(b);                // LeftHip
        bvh << " " << 35 * std::sin(a) << " " << 1 * std::sin(b) << " " << 2 * std::sin(c);                // LeftKnee
        bvh << " " << 25 * std::sin(b) << " " << 5 * std::sin(c) << " " << 3 * std::sin(a);                // RightHip
        bvh << " " << 30 * std::sin(c) << " " << 2 * std::sin(a) << " " << 1 * std::sin(b) << "\n";        // RightKnee
    }
    return bvh.str();
}

struct HandComputed {
    double rmseDeg = 0;
    double mpjpeMm = 0;
    long frames = 0;
};

// By hand. On a hidden frame t of a gap [s, s + G) the shoulder is off by
// an angle δ about its z axis: hold-last gives θ(s − 1), so δ = θ(t) −
// θ(s − 1); the chord from θ(s − 1) to θ(s + G) is off a parabola by
// δ = kCurve·(t − s + 1)·(s + G − t). The straight elbow is exact. So the
// RMSE over both hidden joints is sqrt(Σ δ² / (2·frames)), and the two
// moved points, at 10 and 20 units from the shoulder, each move by
// 2·r·sin(δ/2): MPJPE = 15 · 2·sin(δ/2) units a frame.
HandComputed byHand(bool interpolate, int gap, const std::vector<int> &starts)
{
    HandComputed e;
    double squares = 0, mpjpe = 0;
    for (int s : starts)
        for (int t = s; t < s + gap; ++t) {
            const double delta = interpolate ? kCurve * (t - s + 1) * (s + gap - t)
                                             : kCurve * (double(t) * t - double(s - 1) * (s - 1));
            squares += delta * delta;
            mpjpe += kMmPerUnit * 15.0 * 2.0 * std::sin(std::fabs(delta) * kPi / 360.0);
            ++e.frames;
        }
    e.rmseDeg = std::sqrt(squares / (2.0 * e.frames));
    e.mpjpeMm = mpjpe / e.frames;
    return e;
}

const host::BenchmarkRow &rowOf(const host::BenchmarkResult &result, double gap, const std::string &method)
{
    for (const auto &row : result.rows)
        if (row.gapSeconds == gap && row.method == method) return row;
    static host::BenchmarkRow none;
    ADD_FAILURE() << "no row " << method << " at " << gap << " s";
    return none;
}

class CompletionBenchmark : public ::testing::Test {
protected:
    void SetUp() override
    {
        const std::string dir = test::makeTempDir("completion-bench");
        const std::string path = test::writeFile(dir + "/synthetic.bvh", syntheticClip());
        clips_.push_back({path, host::loadMotion(path)});
        host::TrainingOptions options;
        const std::unique_ptr<host::PostureShard> shard = host::accumulatePostureData({path}, options);
        basis_ = std::make_unique<EigenBasis>();
        host::buildBasis(*shard, BasisOptions{}, "", *basis_);
    }

    std::vector<host::BenchmarkClip> clips_;
    std::unique_ptr<EigenBasis> basis_;
};

TEST_F(CompletionBenchmark, HoldLastAndLinearInterpolationMatchTheHandComputedErrors)
{
    host::BenchmarkOptions options;
    options.masks = {host::bodyMaskByName("left-arm")};
    options.mmPerUnit = kMmPerUnit;
    options.methods = host::selectBenchmarkMethods(host::defaultBenchmarkMethods(), "hold-last,linear-interp,mean");
    const host::BenchmarkResult result = host::runCompletionBenchmark(*basis_, clips_, options);
    EXPECT_EQ(result.clips, 1);
    EXPECT_EQ(result.frames, kFrames);
    ASSERT_EQ(result.rows.size(), 6u);

    // 1 s gaps start at frames 30 and 90 (each with 1 s visible before and
    // after); one 3 s gap fits, at frame 30.
    const struct {
        double gapSeconds;
        int gap;
        std::vector<int> starts;
    } cases[] = {{1.0, 30, {30, 90}}, {3.0, 90, {30}}};
    for (const auto &c : cases) {
        for (bool interpolate : {false, true}) {
            const HandComputed e = byHand(interpolate, c.gap, c.starts);
            const host::BenchmarkRow &row = rowOf(result, c.gapSeconds, interpolate ? "linear-interp" : "hold-last");
            EXPECT_EQ(row.hiddenFrames, e.frames);
            EXPECT_EQ(row.hiddenParameters, 6);
            EXPECT_NEAR(row.rmseDeg, e.rmseDeg, 1e-9) << row.method << " " << c.gapSeconds;
            EXPECT_NEAR(row.mpjpeMm, e.mpjpeMm, 1e-9) << row.method << " " << c.gapSeconds;
            EXPECT_EQ(row.microsPerCompletion, -1.0);
            EXPECT_EQ(row.predictedRmseDeg, -1.0);
        }
        EXPECT_NEAR(rowOf(result, c.gapSeconds, "hold-last").holdLastShare, 1.0, 1e-12);
        EXPECT_TRUE(std::isfinite(rowOf(result, c.gapSeconds, "mean").mpjpeMm));
        EXPECT_GE(rowOf(result, c.gapSeconds, "mean").microsPerCompletion, 0.0);
    }
    // The same numbers written out: 1 s hold-last RMSE sqrt(Σδ²/120) = 7.694 deg.
    EXPECT_NEAR(rowOf(result, 1.0, "hold-last").rmseDeg, 7.694024, 1e-6);
    EXPECT_NEAR(rowOf(result, 3.0, "linear-interp").mpjpeMm, 14.603176, 1e-6);
}

TEST_F(CompletionBenchmark, TargetsAreJudgedPerMaskAndGap)
{
    host::BenchmarkOptions options;
    options.masks = {host::bodyMaskByName("left-arm")};
    options.gapSeconds = {1.0};
    options.mmPerUnit = kMmPerUnit;
    options.methods =
        host::selectBenchmarkMethods(host::defaultBenchmarkMethods({0.2}), "hold-last,regularised,temporal");
    const host::BenchmarkResult result = host::runCompletionBenchmark(*basis_, clips_, options);
    ASSERT_EQ(result.rows.size(), CompletionOptions{}.shrinkage > 0 ? 5u : 4u);
    const host::BenchmarkRow &hold = rowOf(result, 1.0, "hold-last");
    const host::BenchmarkRow &temporal = rowOf(result, 1.0, "temporal");
    EXPECT_TRUE(temporal.hasTarget);
    EXPECT_EQ(temporal.pass, temporal.mpjpeMm <= 0.8 * hold.mpjpeMm);
    EXPECT_NEAR(temporal.holdLastShare, temporal.mpjpeMm / hold.mpjpeMm, 1e-12);
    // A shrinkage of the sweep has no target; the core's default one does.
    EXPECT_FALSE(rowOf(result, 1.0, "regularised s=0.2").hasTarget);
    const double coreDefault = CompletionOptions{}.shrinkage;
    std::ostringstream chosenLabel;
    chosenLabel << "regularised s=" << coreDefault;
    const host::BenchmarkRow &chosen = rowOf(result, 1.0, chosenLabel.str());
    EXPECT_TRUE(chosen.hasTarget);
    EXPECT_EQ(chosen.pass, chosen.mpjpeMm <= rowOf(result, 1.0, "regularised s=0").mpjpeMm);
    std::ostringstream markdown, csv;
    host::writeBenchmarkMarkdown(markdown, result);
    host::writeBenchmarkCsv(csv, result);
    EXPECT_NE(markdown.str().find("| left-arm | 1 | hold-last | 6 | "), std::string::npos) << markdown.str();
    EXPECT_EQ(csv.str().rfind("mask,gap_s,method,hidden_parameters,hidden_frames,rmse_deg,predicted_rmse_deg,mpjpe_mm", 0), 0u);
}

TEST_F(CompletionBenchmark, TheBasisDynamicsRowIsTheTemporalFilterWithoutLearningAndHasNoTarget)
{
    const std::vector<host::BenchmarkMethod> methods =
        host::selectBenchmarkMethods(host::defaultBenchmarkMethods(), "temporal,temporal (basis dynamics)");
    ASSERT_EQ(methods.size(), 2u);
    EXPECT_TRUE(methods[0].options.learnDynamics);
    EXPECT_EQ(methods[0].target, host::BenchmarkMethod::Target::Temporal);
    EXPECT_EQ(methods[1].options.method, CompletionMethod::Temporal);
    EXPECT_FALSE(methods[1].options.learnDynamics);
    EXPECT_EQ(methods[1].target, host::BenchmarkMethod::Target::None);
    // No comma in a label: the CSV does not quote it.
    for (const auto &method : host::defaultBenchmarkMethods({0.1}))
        EXPECT_EQ(method.label.find(','), std::string::npos) << method.label;
}

TEST_F(CompletionBenchmark, UnknownMethodsAndShortClipsAreErrors)
{
    try {
        host::selectBenchmarkMethods(host::defaultBenchmarkMethods(), "hold-last,kalman");
        FAIL() << "no error";
    } catch (const std::runtime_error &e) {
        EXPECT_EQ(std::string(e.what()).rfind("unknown benchmark method 'kalman' (known: mean, hold-last, ", 0), 0u);
    }
    host::BenchmarkOptions options;
    options.masks = {host::bodyMaskByName("left-arm")};
    options.gapSeconds = {4.0};
    options.mmPerUnit = kMmPerUnit;
    try {
        host::runCompletionBenchmark(*basis_, clips_, options);
        FAIL() << "no error";
    } catch (const std::runtime_error &e) {
        EXPECT_EQ(std::string(e.what()), "no clip is long enough for a gap of 4.00 s with 1.00 s visible around it");
    }
}

}  // namespace
}  // namespace eigentrack
