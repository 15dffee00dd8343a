// The temporal completion's learnt blend (CompletionOptions::learnBlend): a
// hidden joint's estimate is a convex combination of the filter's, its
// hold-last value and its recent average, with the weights that would have
// done best at the person's own past gaps.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <random>

#include "eigentrack/posture_completion.hpp"
#include "posture_fixtures.hpp"

namespace {

using namespace eigentrack;

constexpr int kM = 9;
constexpr int kVisible = 20;
constexpr int kGap = 20;
constexpr int kGaps = 16;

// Slow parameters; joint 1 (parameters 3..5) follows joint 0 (0..2) with
// the given gain, plus a little noise of its own.
void step(Eigen::VectorXd &x, double gain, std::mt19937 &rng)
{
    std::normal_distribution<double> normal(0.0, 0.02);
    std::normal_distribution<double> own(0.0, 0.002);
    for (int i = 0; i < kM; ++i) x[i] = 0.99 * x[i] + normal(rng);
    for (int i = 3; i < 6; ++i) x[i] = gain * x[i - 3] + own(rng);
}

// Training: joint 1 moves exactly as joint 0.
std::unique_ptr<EigenBasis> coupledBasis(const test::ThreeJointModel &model)
{
    std::mt19937 rng(3);
    auto statistics = std::make_unique<PostureStatistics>();
    statistics->reset(kM, 30.0);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(kM);
    for (int t = 0; t < 20000; ++t) {
        step(x, 1.0, rng);
        statistics->addFrame(PostureVector(x));
    }
    return test::buildBasis(model, *statistics);
}

struct GapErrors {
    double early = 0.0;  // mean absolute error of joint 1 over the first 4 gaps
    double late = 0.0;   // ... over the last 4
};

// The person moves joint 1 with half of joint 0's motion; kGaps gaps hide
// joint 1 for kGap frames after kVisible frames in view. hold: score
// hold-last instead of the completer.
GapErrors stream(const EigenBasis &basis, const CompletionOptions &options, bool hold)
{
    auto completer = std::make_unique<PostureCompleter>();
    EXPECT_TRUE(completer->configure(basis, options));
    std::mt19937 rng(8);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(kM);
    PostureVector last = PostureVector::Zero(kM);
    GapErrors errors;
    const int period = kVisible + kGap;
    for (int t = 0; t < kGaps * period; ++t) {
        step(y, 0.5, rng);
        const bool hidden = t % period >= kVisible;
        PostureMask mask = PostureMask::all(kM);
        PostureVector x = y;
        if (hidden)
            for (int i = 3; i < 6; ++i) {
                mask.observed[i] = false;
                x[i] = 1e9;
            }
        EXPECT_TRUE(completer->complete(x, mask, 1.0 / 30.0));
        if (!hidden) {
            last = x;
            continue;
        }
        const int gap = t / period;
        double error = 0.0;
        for (int i = 3; i < 6; ++i) error += std::fabs((hold ? last[i] : x[i]) - y[i]) / 3.0;
        if (gap < 4) errors.early += error / (4.0 * kGap);
        if (gap >= kGaps - 4) errors.late += error / (4.0 * kGap);
    }
    return errors;
}

TEST(CompletionBlend, LearnsHowMuchOfTheFiltersCouplingThePersonHas)
{
    // The filter's dynamics come from training, where joint 1 moves as
    // joint 0 does (they are not learnt from the person here:
    // learnDynamics = false; a random walk, meanReversion = 0, so that only
    // that coupling moves it), so in a gap it moves joint 1 by the whole of
    // joint 0's motion; hold-last by none of it. The person's joint 1 makes
    // half of it: the two are off by the same amount in opposite
    // directions. The gaps seen so far show that; after 12 gaps the blend
    // must be at least 4 times better than either.
    const test::ThreeJointModel model = test::threeJointModel();
    std::unique_ptr<EigenBasis> basis = coupledBasis(model);
    ASSERT_TRUE(basis);
    CompletionOptions options;
    options.learnBlend = true;
    options.learnDynamics = false;
    options.meanReversion = 0.0;
    const GapErrors blended = stream(*basis, options, false);
    const GapErrors held = stream(*basis, options, true);
    options.learnBlend = false;
    const GapErrors filtered = stream(*basis, options, false);
    EXPECT_LT(blended.late, held.late / 4.0) << "hold-last " << held.late << ", filter " << filtered.late;
    EXPECT_LT(blended.late, filtered.late / 4.0) << "hold-last " << held.late << ", filter " << filtered.late;
    // It learnt that: over the first gaps, with little or nothing scored,
    // it was the filter, or close to it.
    EXPECT_GT(blended.early, 0.5 * filtered.early);
}

TEST(CompletionBlend, IsTheFilterAloneUntilAGapHasBeenScored)
{
    const test::ThreeJointModel model = test::threeJointModel();
    std::unique_ptr<EigenBasis> basis = coupledBasis(model);
    ASSERT_TRUE(basis);
    CompletionOptions options;
    options.learnBlend = true;
    auto blended = std::make_unique<PostureCompleter>();
    auto filter = std::make_unique<PostureCompleter>();
    ASSERT_TRUE(blended->configure(*basis, options));
    options.learnBlend = false;
    ASSERT_TRUE(filter->configure(*basis, options));
    std::mt19937 rng(4);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(kM);
    for (int t = 0; t < kVisible + kGap; ++t) {
        step(y, 0.5, rng);
        PostureVector x = y;
        PostureMask mask = PostureMask::all(kM);
        if (t >= kVisible) mask.observed[4] = false;
        PostureVector same = x;
        ASSERT_TRUE(blended->complete(x, mask, 1.0 / 30.0));
        ASSERT_TRUE(filter->complete(same, mask, 1.0 / 30.0));
        EXPECT_EQ(x[4], same[4]) << t;
    }
}

TEST(CompletionBlend, RejectsBadOptions)
{
    const test::ThreeJointModel model = test::threeJointModel();
    std::unique_ptr<EigenBasis> basis = coupledBasis(model);
    ASSERT_TRUE(basis);
    auto completer = std::make_unique<PostureCompleter>();
    CompletionOptions options;
    options.learnBlend = true;
    options.blendHalfLifeGaps = 0.0;
    const char *expected = "completion: blend prior gaps must not be negative, the blend half-life must be positive, "
                           "recent average frames 0 or at least 1";
    EXPECT_STREQ(completer->configure(*basis, options).message(), expected);
    options.blendHalfLifeGaps = 30.0;
    options.recentAverageFrames = 0.5;
    EXPECT_STREQ(completer->configure(*basis, options).message(), expected);
    options.recentAverageFrames = 10.0;
    options.dynamicsShrinkagePerParameter = -1.0;
    EXPECT_STREQ(completer->configure(*basis, options).message(),
                 "completion: dynamics shrinkage per parameter -1 is negative");
}

}  // namespace
