// The compiled-in basis (data/basis/cmu_basis.hpp, exported from cmu.etb)
// gives exactly the completions the file gives.
#include <gtest/gtest.h>

#include <memory>

#include "../data/basis/cmu_basis.hpp"
#include "eigentrack/basis_file.hpp"
#include "eigentrack/bvh.hpp"
#include "eigentrack/posture_completion.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;

TEST(BasisHeader, CompletesExactlyAsTheFileItWasExportedFrom)
{
    auto fromFile = std::make_unique<EigenBasis>();
    auto fromHeader = std::make_unique<EigenBasis>();
    ASSERT_TRUE(readBasisFile(test::dataPath("basis/cmu.etb").c_str(), *fromFile));
    const Status loaded = EigenBasis::fromTables(kCmuBasis, *fromHeader);
    ASSERT_TRUE(loaded) << loaded.message();
    EXPECT_EQ(fromHeader->signature(), fromFile->signature());
    EXPECT_EQ(fromHeader->eigenvectors(), fromFile->eigenvectors());
    EXPECT_EQ(fromHeader->dynamics(), fromFile->dynamics());

    BvhReader reader;
    ASSERT_TRUE(reader.open(test::dataPath("cmu/131_01.bvh").c_str()));
    Expected<PostureLayout> layout = fromHeader->layoutFor(reader.skeleton());
    ASSERT_TRUE(layout) << layout.status().message();
    PostureMask mask = PostureMask::all(layout->size());
    ASSERT_TRUE(layout->hideJoints(reader.skeleton(), "LeftShoulder,LeftElbow,LeftWrist,RightKnee", mask));
    for (CompletionMethod method : {CompletionMethod::Paper, CompletionMethod::Regularised, CompletionMethod::Temporal}) {
        auto a = std::make_unique<PostureCompleter>();
        auto b = std::make_unique<PostureCompleter>();
        CompletionOptions options;
        options.method = method;
        ASSERT_TRUE(a->configure(*fromFile, options));
        ASSERT_TRUE(b->configure(*fromHeader, options));
        std::vector<double> channels(reader.skeleton().channelCount());
        BvhReader frames;
        ASSERT_TRUE(frames.open(test::dataPath("cmu/131_01.bvh").c_str()));
        for (int f = 0; f < 40; ++f) {
            ASSERT_TRUE(frames.readFrame(channels.data()));
            if (f % 4) continue;  // 120 frames/s read, the basis' 30 used
            Pose pose = Pose::rest(reader.skeleton());
            poseFromChannels(reader.skeleton(), channels.data(), pose);
            PostureVector x, y;
            layout->postureFromPose(pose, x);
            y = x;
            Expected<Completion> ca = a->complete(x, mask, 1.0 / 30), cb = b->complete(y, mask, 1.0 / 30);
            ASSERT_TRUE(ca && cb);
            EXPECT_EQ(x, y) << completionMethodName(method) << " frame " << f;
            EXPECT_EQ(ca->variance, cb->variance);
        }
    }
}

}  // namespace
