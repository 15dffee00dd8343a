// The temporal completion learns the person's dynamics online (consecutive
// fully observed frames, refitted every 30 pairs and at the start of a gap)
// and, with learnBlend, the blend weights at every gap, without reaching the heap:
// allocation_test.cpp's CompletionAllocation never shows it two fully
// observed frames in a row, this does.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "eigentrack/posture_completion.hpp"
#include "posture_fixtures.hpp"

namespace {

using namespace eigentrack;

TEST(LearntDynamicsAllocation, StreamingAndRefittingTheDynamicsAllocateNothing)
{
    const test::ThreeJointModel model = test::threeJointModel();
    std::mt19937 rng(6);
    const Eigen::MatrixXd v = test::randomRotation(9, rng);
    const Eigen::VectorXd lambda = Eigen::VectorXd::LinSpaced(9, 0.3, 0.01);
    auto statistics = std::make_unique<PostureStatistics>();
    statistics->reset(9, 30.0);
    std::vector<PostureVector> samples;
    for (int i = 0; i < 2000; ++i) {
        samples.push_back(test::gaussianSample(Eigen::VectorXd::Zero(9), v, lambda, rng));
        statistics->addFrame(samples.back());
    }
    std::unique_ptr<EigenBasis> basis = test::buildBasis(model, *statistics);
    ASSERT_TRUE(basis);
    auto completer = std::make_unique<PostureCompleter>();
    for (int variant = 0; variant < 3; ++variant) {
        const bool adaptive = variant == 1;
        CompletionOptions options;
        options.learnDynamics = true;
        options.adaptive = adaptive;
        options.learnBlend = variant == 2;  // scored at every reappearance
        ASSERT_TRUE(completer->configure(*basis, options));
        long failures = 0;
        double checksum = 0.0;
        test::CountingWindow window;
        for (int i = 0; i < 1000; ++i) {
            PostureVector x = samples[static_cast<std::size_t>(i)];
            PostureMask mask = PostureMask::all(9);
            // 60 frames in view (about 2 refits), then 30 with a joint hidden.
            if (i % 90 >= 60) mask.observed[3] = mask.observed[4] = mask.observed[5] = false;
            failures += !completer->complete(x, mask, 1.0 / 30.0).isOk();
            checksum += x.sum();
        }
        const test::AllocationCounts counts = window.stop();
        EXPECT_EQ(failures, 0);
        EXPECT_TRUE(std::isfinite(checksum));
        EXPECT_EQ(counts.total(), 0) << "variant " << variant << "\n" << test::firstAllocation();
    }
}

}  // namespace
