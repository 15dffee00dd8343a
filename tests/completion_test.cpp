// Completion of hidden posture parameters: each method against the answer
// it must give, computed here independently with dense Eigen.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <memory>
#include <random>

#include "eigentrack/posture_completion.hpp"
#include "posture_fixtures.hpp"

namespace {

using namespace eigentrack;

constexpr int kM = 9;

struct Fixture {
    test::ThreeJointModel model = test::threeJointModel();
    std::unique_ptr<EigenBasis> basis;
    Eigen::VectorXd mean;
    Eigen::MatrixXd v;
    Eigen::VectorXd lambda;
};

// Data in a 3-dimensional subspace of R^9, plus a little isotropic noise.
Fixture subspaceFixture(double noise)
{
    Fixture f;
    std::mt19937 rng(21);
    f.v = test::randomRotation(kM, rng);
    f.mean = Eigen::VectorXd::LinSpaced(kM, 0.1, 0.9);
    f.lambda = Eigen::VectorXd::Constant(kM, noise);
    f.lambda.head(3) << 0.4, 0.2, 0.1;
    auto statistics = std::make_unique<PostureStatistics>();
    statistics->reset(kM, 30.0);
    for (int i = 0; i < 5000; ++i) statistics->addFrame(test::gaussianSample(f.mean, f.v, f.lambda, rng));
    BasisOptions options;
    options.components = 3;
    f.basis = test::buildBasis(f.model, *statistics, options);
    return f;
}

PostureMask hideParameters(std::initializer_list<int> hidden)
{
    PostureMask mask = PostureMask::all(kM);
    for (int i : hidden) mask.observed[i] = false;
    return mask;
}

PostureVector inSubspace(const EigenBasis &basis, const Eigen::Vector3d &a)
{
    PostureVector x = basis.mean() + basis.eigenvectors().leftCols(3) * a;
    return x;
}

Expected<Completion> run(const EigenBasis &basis, CompletionMethod method, PostureVector &x, const PostureMask &mask)
{
    auto completer = std::make_unique<PostureCompleter>();
    CompletionOptions options;
    options.method = method;
    Status status = completer->configure(basis, options);
    if (!status) return status;
    return completer->complete(x, mask, 0.0);
}

TEST(Completion, PaperAndLeastSquaresAreExactForPosesInTheSubspace)
{
    Fixture f = subspaceFixture(0.0);
    ASSERT_TRUE(f.basis);
    const PostureVector truth = inSubspace(*f.basis, Eigen::Vector3d(0.3, -0.5, 0.2));
    const PostureMask mask = hideParameters({0, 1, 2, 7});
    for (CompletionMethod method : {CompletionMethod::Paper, CompletionMethod::LeastSquares}) {
        PostureVector x = truth;
        for (int i : {0, 1, 2, 7}) x[i] = 1e6;  // must not matter
        Expected<Completion> result = run(*f.basis, method, x, mask);
        ASSERT_TRUE(result) << result.status().message();
        EXPECT_EQ(result->hidden, 4);
        EXPECT_LT((x - truth).cwiseAbs().maxCoeff(), 1e-7) << completionMethodName(method);
    }
}

TEST(Completion, RegularisedIsTheGaussianConditionalOfTheFullCovariance)
{
    Fixture f = subspaceFixture(0.01);
    ASSERT_TRUE(f.basis);
    PostureMatrix s;
    f.basis->covariance(s);
    const Eigen::MatrixXd cov = s;
    const Eigen::VectorXd c = f.basis->mean();
    const int hidden[] = {3, 4, 5};
    const int observed[] = {0, 1, 2, 6, 7, 8};
    Eigen::MatrixXd soo(6, 6), sho(3, 6);
    for (int r = 0; r < 6; ++r)
        for (int k = 0; k < 6; ++k) soo(r, k) = cov(observed[r], observed[k]);
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 6; ++k) sho(r, k) = cov(hidden[r], observed[k]);
    std::mt19937 rng(4);
    PostureVector x = test::gaussianSample(f.mean, f.v, f.lambda, rng);
    Eigen::VectorXd d(6);
    for (int r = 0; r < 6; ++r) d[r] = x[observed[r]] - c[observed[r]];
    const Eigen::VectorXd expected = Eigen::VectorXd(c(Eigen::seqN(3, 3))) + sho * soo.inverse() * d;
    Eigen::MatrixXd shh(3, 3);
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) shh(r, k) = cov(hidden[r], hidden[k]);
    const double variance = (shh - sho * soo.inverse() * sho.transpose()).trace() / 3;

    const PostureMask mask = hideParameters({3, 4, 5});
    Expected<Completion> result = run(*f.basis, CompletionMethod::Regularised, x, mask);
    ASSERT_TRUE(result);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(x[3 + r], expected[r], 1e-7);
    EXPECT_NEAR(result->variance, variance, 1e-9);
    EXPECT_LT(result->variance, cov.diagonal().segment(3, 3).mean());
}

TEST(Completion, RegularisedIsDefinedWhenAlmostEverythingIsHidden)
{
    Fixture f = subspaceFixture(0.01);
    PostureVector x = f.basis->mean();
    x[8] += 0.3;
    const PostureMask mask = hideParameters({0, 1, 2, 3, 4, 5, 6, 7});
    Expected<Completion> result = run(*f.basis, CompletionMethod::Regularised, x, mask);
    ASSERT_TRUE(result);
    EXPECT_TRUE(x.allFinite());
    EXPECT_EQ(x[8], f.basis->mean()[8] + 0.3);
    // Everything hidden: the mean, with the prior variance.
    PostureVector all = f.basis->mean();
    all.array() += 5.0;
    PostureMask none;
    ASSERT_TRUE(run(*f.basis, CompletionMethod::Regularised, all, none));
    EXPECT_LT((all - f.basis->mean()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Completion, MeanFillsTheTrainingMean)
{
    Fixture f = subspaceFixture(0.01);
    PostureVector x = PostureVector::Zero(kM);
    ASSERT_TRUE(run(*f.basis, CompletionMethod::Mean, x, hideParameters({2, 5})));
    EXPECT_EQ(x[2], f.basis->mean()[2]);
    EXPECT_EQ(x[5], f.basis->mean()[5]);
    EXPECT_EQ(x[0], 0.0);
}

TEST(Completion, TemporalFollowsTheDynamicsThroughAGapAndKeepsObservedValues)
{
    // Linear dynamics x_t − c = A (x_{t−1} − c) + w.
    Fixture f;
    std::mt19937 rng(9);
    const Eigen::MatrixXd q = test::randomRotation(kM, rng);
    const Eigen::MatrixXd a = q * Eigen::VectorXd::LinSpaced(kM, 0.98, 0.6).asDiagonal() * q.transpose();
    const Eigen::VectorXd c = Eigen::VectorXd::Constant(kM, -0.1);
    std::normal_distribution<double> normal(0.0, 0.05);
    auto statistics = std::make_unique<PostureStatistics>();
    statistics->reset(kM, 30.0);
    Eigen::VectorXd x = c;
    for (int t = 0; t < 60000; ++t) {
        Eigen::VectorXd w(kM);
        for (int i = 0; i < kM; ++i) w[i] = normal(rng);
        x = c + a * (x - c) + w;
        statistics->addFrame(PostureVector(x));
    }
    auto basis = test::buildBasis(f.model, *statistics);
    ASSERT_TRUE(basis);
    auto completer = std::make_unique<PostureCompleter>();
    CompletionOptions options;
    options.method = CompletionMethod::Temporal;
    options.observationVariance = 1e-10;
    options.meanReversion = 1.0;  // the dynamics exactly as learnt
    options.dynamicsShrinkagePerParameter = 0.0;
    ASSERT_TRUE(completer->configure(*basis, options));

    const Eigen::VectorXd start = c + Eigen::VectorXd::LinSpaced(kM, 0.5, -0.5);
    PostureVector seen = start;
    ASSERT_TRUE(completer->complete(seen, PostureMask::all(kM), 0.0));
    EXPECT_LT((Eigen::VectorXd(seen) - start).cwiseAbs().maxCoeff(), 1e-12);  // observed values are kept
    // Everything hidden for 10 frames: the prediction c + A^n (x_0 − c).
    Eigen::VectorXd expected = start;
    const Eigen::MatrixXd learnt = basis->dynamics();
    const Eigen::VectorXd learntMean = basis->mean();
    for (int n = 1; n <= 10; ++n) {
        PostureVector hidden = PostureVector::Constant(kM, 1e9);
        Expected<Completion> result = completer->complete(hidden, PostureMask(), 1.0 / 30.0);
        ASSERT_TRUE(result) << result.status().message();
        expected = learntMean + learnt * (expected - learntMean);
        EXPECT_LT((Eigen::VectorXd(hidden) - expected).cwiseAbs().maxCoeff(), 1e-8) << n;
        EXPECT_EQ(result->hidden, kM);
    }
    PostureVector odd = start;
    EXPECT_STREQ(completer->complete(odd, PostureMask(), 0.5 / 30.0).status().message(),
                 "temporal completion: a frame interval of 0.0166667 s is not a whole number of the basis' 1/30 s "
                 "(train the basis at this rate)");
}

TEST(Completion, TemporalShrinksTheLearntDynamicsByHowFewFramesTheyWereLearntFrom)
{
    // s = κ·m / (κ·m + N): with N = 60000 training frames, m = 9 and
    // κ = 60000 / 9, s = 1/2, so everything hidden follows
    // A' = I − r·(1 − s)·(I − A) with half the mean reversion.
    std::mt19937 rng(9);
    const Eigen::MatrixXd q = test::randomRotation(kM, rng);
    const Eigen::MatrixXd a = q * Eigen::VectorXd::LinSpaced(kM, 0.98, 0.6).asDiagonal() * q.transpose();
    std::normal_distribution<double> normal(0.0, 0.05);
    auto statistics = std::make_unique<PostureStatistics>();
    statistics->reset(kM, 30.0);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(kM);
    for (int t = 0; t < 60000; ++t) {
        Eigen::VectorXd w(kM);
        for (int i = 0; i < kM; ++i) w[i] = normal(rng);
        x = a * x + w;
        statistics->addFrame(PostureVector(x));
    }
    Fixture f;
    auto basis = test::buildBasis(f.model, *statistics);
    ASSERT_TRUE(basis);
    ASSERT_EQ(basis->provenance().frames, 60000u);
    auto completer = std::make_unique<PostureCompleter>();
    CompletionOptions options;
    options.observationVariance = 1e-10;
    options.meanReversion = 0.8;
    options.dynamicsShrinkagePerParameter = 60000.0 / 9.0;
    ASSERT_TRUE(completer->configure(*basis, options));
    const Eigen::VectorXd start = Eigen::VectorXd::LinSpaced(kM, 0.5, -0.5);
    PostureVector seen = start;
    ASSERT_TRUE(completer->complete(seen, PostureMask::all(kM), 0.0));
    const Eigen::MatrixXd shrunk =
        Eigen::MatrixXd::Identity(kM, kM) - 0.4 * (Eigen::MatrixXd::Identity(kM, kM) - Eigen::MatrixXd(basis->dynamics()));
    const Eigen::VectorXd c = basis->mean();
    Eigen::VectorXd expected = start;
    for (int n = 1; n <= 10; ++n) {
        PostureVector hidden = PostureVector::Constant(kM, 1e9);
        ASSERT_TRUE(completer->complete(hidden, PostureMask(), 1.0 / 30.0));
        expected = c + shrunk * (expected - c);
        EXPECT_LT((Eigen::VectorXd(hidden) - expected).cwiseAbs().maxCoeff(), 1e-8) << n;
    }
}

TEST(Completion, MeanReversionZeroHoldsAHiddenPartThatNothingCorrelatesWith)
{
    // With r = 0 the prediction is a random walk: a parameter hidden from
    // the first frame of a gap keeps its last value while nothing observed
    // moves.
    Fixture f = subspaceFixture(0.01);
    auto completer = std::make_unique<PostureCompleter>();
    CompletionOptions options;
    options.method = CompletionMethod::Temporal;
    options.meanReversion = 0.0;
    ASSERT_TRUE(completer->configure(*f.basis, options));
    PostureVector seen = f.basis->mean();
    seen[4] += 0.5;
    ASSERT_TRUE(completer->complete(seen, PostureMask::all(kM), 0.0));
    double held = 0.0;
    for (int n = 0; n < 30; ++n) {
        PostureVector x = seen;
        x[4] = 1e9;
        ASSERT_TRUE(completer->complete(x, hideParameters({4}), 1.0 / 30.0));
        if (n == 0) held = x[4];
        // The first estimate is the last observation through the filter's
        // small measurement noise (1e-4 rad² against a 1e-2 prior).
        EXPECT_NEAR(x[4], seen[4], 0.01);
        EXPECT_NEAR(x[4], held, 1e-6) << n;
    }
    options.meanReversion = 1.5;
    EXPECT_STREQ(completer->configure(*f.basis, options).message(), "completion: mean reversion 1.5 is not in [0, 1]");
}

TEST(Completion, AdaptiveMovesTheMeanTowardsThePerson)
{
    Fixture f = subspaceFixture(0.01);
    auto completer = std::make_unique<PostureCompleter>();
    CompletionOptions options;
    options.method = CompletionMethod::Mean;
    options.adaptive = true;
    options.adaptivePriorFrames = 100;
    options.adaptiveHalfLifeFrames = 1e12;  // no forgetting: an exact blend
    ASSERT_TRUE(completer->configure(*f.basis, options));
    const PostureVector person = f.basis->mean() + PostureVector::Constant(kM, 0.2);
    for (int i = 0; i < 300; ++i) {
        PostureVector x = person;
        ASSERT_TRUE(completer->complete(x, PostureMask::all(kM), 1.0 / 30.0));
    }
    PostureVector x = person;
    ASSERT_TRUE(completer->complete(x, hideParameters({4}), 1.0 / 30.0));
    // 300 frames of the person against 100 of training: 3/4 of the way.
    EXPECT_NEAR(x[4], f.basis->mean()[4] + 0.75 * 0.2, 1e-6);
}

TEST(Completion, PaperAndLeastSquaresReportTheVarianceOfTheirError)
{
    // Poses drawn from the basis' own distribution: the reported variance is
    // the expected squared error of a hidden parameter, so over many poses
    // it matches the measured mean squared error.
    Fixture f = subspaceFixture(0.01);
    std::mt19937 rng(5);
    const PostureMask mask = hideParameters({0, 1, 2, 7});
    for (CompletionMethod method : {CompletionMethod::Paper, CompletionMethod::LeastSquares}) {
        auto completer = std::make_unique<PostureCompleter>();
        CompletionOptions options;
        options.method = method;
        ASSERT_TRUE(completer->configure(*f.basis, options));
        double squares = 0.0, reported = 0.0;
        const int poses = 4000;
        for (int n = 0; n < poses; ++n) {
            const PostureVector truth = test::gaussianSample(f.mean, f.v, f.lambda, rng);
            PostureVector x = truth;
            Expected<Completion> result = completer->complete(x, mask, 0.0);
            ASSERT_TRUE(result) << result.status().message();
            for (int i : {0, 1, 2, 7}) squares += (x[i] - truth[i]) * (x[i] - truth[i]) / 4.0;
            reported += result->variance;
        }
        EXPECT_NEAR(reported / squares, 1.0, 0.1) << completionMethodName(method);
    }
}

// A basis of nine independent slow parameters (AR(1), 0.99) and a person
// who moves parameter 4 exactly as parameter 1, which the training cannot
// know. The error of a hidden parameter 4 from frame gapStart on.
class CoupledPerson {
public:
    CoupledPerson()
    {
        std::mt19937 rng(3);
        std::normal_distribution<double> normal(0.0, 0.02);
        auto statistics = std::make_unique<PostureStatistics>();
        statistics->reset(kM, 30.0);
        Eigen::VectorXd x = Eigen::VectorXd::Zero(kM);
        for (int t = 0; t < 20000; ++t) {
            for (int i = 0; i < kM; ++i) x[i] = 0.99 * x[i] + normal(rng);
            statistics->addFrame(PostureVector(x));
        }
        basis_ = test::buildBasis(fixture_.model, *statistics);
    }

    bool ready() const { return basis_ != nullptr; }

    double hiddenError(const CompletionOptions &options, int frames, int gapStart) const
    {
        auto completer = std::make_unique<PostureCompleter>();
        EXPECT_TRUE(completer->configure(*basis_, options));
        std::mt19937 person(8);
        std::normal_distribution<double> normal(0.0, 0.02);
        Eigen::VectorXd y = Eigen::VectorXd::Zero(kM);
        double error = 0.0;
        for (int t = 0; t < frames; ++t) {
            for (int i = 0; i < kM; ++i) y[i] = 0.99 * y[i] + normal(person);
            y[4] = y[1];
            PostureVector seen = y;
            const bool hidden = t >= gapStart;
            const PostureMask mask = hidden ? hideParameters({4}) : PostureMask::all(kM);
            if (hidden) seen[4] = 1e9;
            EXPECT_TRUE(completer->complete(seen, mask, 1.0 / 30.0));
            if (hidden) error += std::fabs(seen[4] - y[4]);
        }
        return error;
    }

private:
    Fixture fixture_;
    std::unique_ptr<EigenBasis> basis_;
};

TEST(Completion, TemporalLearnsThePersonsOwnCouplingFromFullyObservedFrames)
{
    // Once the completer has seen the coupling on fully observed frames, a
    // hidden parameter 4 follows parameter 1.
    const CoupledPerson person;
    ASSERT_TRUE(person.ready());
    double error[2] = {};
    for (bool learn : {false, true}) {
        CompletionOptions options;
        options.method = CompletionMethod::Temporal;
        options.learnDynamics = learn;
        options.dynamicsPriorFrames = 10.0;  // the person's 140 pairs dominate
        error[learn] = person.hiddenError(options, 400, 370);
    }
    EXPECT_LT(error[1], 0.3 * error[0]) << "without: " << error[0] << ", learnt: " << error[1];
}

TEST(Completion, TemporalUsesThePairsSeenBeforeAGapThatComesEarly)
{
    // The gap comes after 25 fully observed frames, before the 30 pairs of
    // a regular refit: refitting on the gap's first frame
    // (refitAtGapStart) is what lets it follow parameter 1.
    const CoupledPerson person;
    ASSERT_TRUE(person.ready());
    double error[2] = {};
    for (bool refit : {false, true}) {
        CompletionOptions options;
        options.refitAtGapStart = refit;
        options.dynamicsPriorFrames = 1.0;  // the person's 24 pairs dominate
        error[refit] = person.hiddenError(options, 55, 25);
    }
    EXPECT_LT(error[1], 0.5 * error[0]) << "without: " << error[0] << ", refitted: " << error[1];
}

TEST(Completion, RejectsBadInputWithAClearError)
{
    Fixture f = subspaceFixture(0.01);
    auto completer = std::make_unique<PostureCompleter>();
    PostureVector x = f.basis->mean();
    EXPECT_STREQ(completer->complete(x, PostureMask::all(kM), 0.0).status().message(),
                 "completion used before configure()");
    CompletionOptions options;
    options.components = 10;
    EXPECT_STREQ(completer->configure(*f.basis, options).message(), "completion: l = 10 is not in 0..9");
    options.components = 0;
    ASSERT_TRUE(completer->configure(*f.basis, options));
    x[1] = std::nan("");
    EXPECT_STREQ(completer->complete(x, PostureMask::all(kM), 0.0).status().message(),
                 "observed posture parameter 1 is not finite");
    PostureVector shorter = PostureVector::Zero(6);
    EXPECT_STREQ(completer->complete(shorter, PostureMask::all(6), 0.0).status().message(),
                 "posture of 6 parameters for a basis of 9");
    EXPECT_STREQ(parseCompletionMethod("kalman").status().message(),
                 "unknown completion method 'kalman' (mean, paper, least-squares, regularised, temporal)");
    EXPECT_EQ(*parseCompletionMethod("least-squares"), CompletionMethod::LeastSquares);
    options.dynamicsHalfLifeFrames = 0.0;
    EXPECT_STREQ(completer->configure(*f.basis, options).message(),
                 "completion: dynamics prior frames and half-life must be positive");
}

}  // namespace
