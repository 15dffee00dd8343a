// The compiled-in bases (data/basis/*_basis.hpp, exported from the .etb
// files beside them) give exactly the completions the files give.
#include <gtest/gtest.h>

#include <memory>

#include "../data/basis/bandai_basis.hpp"
#include "../data/basis/cmu_basis.hpp"
#include "eigentrack/basis_file.hpp"
#include "eigentrack/bvh.hpp"
#include "eigentrack/posture_completion.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;

struct ExportedBasis {
    const BasisTables *tables;
    const char *file;
    const char *clip;          // a clip of the basis' skeleton
    const char *hidden;        // joints hidden for the comparison
    int step;                  // clip frames per basis frame
};

class BasisHeader : public ::testing::TestWithParam<ExportedBasis> {};

TEST_P(BasisHeader, CompletesExactlyAsTheFileItWasExportedFrom)
{
    const ExportedBasis &exported = GetParam();
    auto fromFile = std::make_unique<EigenBasis>();
    auto fromHeader = std::make_unique<EigenBasis>();
    ASSERT_TRUE(readBasisFile(test::dataPath(exported.file).c_str(), *fromFile));
    const Status loaded = EigenBasis::fromTables(*exported.tables, *fromHeader);
    ASSERT_TRUE(loaded) << loaded.message();
    EXPECT_EQ(fromHeader->signature(), fromFile->signature());
    EXPECT_EQ(fromHeader->eigenvectors(), fromFile->eigenvectors());
    EXPECT_EQ(fromHeader->dynamics(), fromFile->dynamics());

    BvhReader reader;
    ASSERT_TRUE(reader.open(test::dataPath(exported.clip).c_str()));
    Expected<PostureLayout> layout = fromHeader->layoutFor(reader.skeleton());
    ASSERT_TRUE(layout) << layout.status().message();
    PostureMask mask = PostureMask::all(layout->size());
    ASSERT_TRUE(layout->hideJoints(reader.skeleton(), exported.hidden, mask));
    for (CompletionMethod method : {CompletionMethod::Paper, CompletionMethod::Regularised, CompletionMethod::Temporal}) {
        auto a = std::make_unique<PostureCompleter>();
        auto b = std::make_unique<PostureCompleter>();
        CompletionOptions options;
        options.method = method;
        ASSERT_TRUE(a->configure(*fromFile, options));
        ASSERT_TRUE(b->configure(*fromHeader, options));
        std::vector<double> channels(reader.skeleton().channelCount());
        BvhReader frames;
        ASSERT_TRUE(frames.open(test::dataPath(exported.clip).c_str()));
        for (int f = 0; f < 10 * exported.step; ++f) {
            ASSERT_TRUE(frames.readFrame(channels.data()));
            if (f % exported.step) continue;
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

// CMU's clips are 120 frames/s (every 4th frame is the basis' 30), Bandai's 30.
INSTANTIATE_TEST_SUITE_P(
    Shipped, BasisHeader,
    ::testing::Values(ExportedBasis{&kCmuBasis, "basis/cmu.etb", "cmu/131_01.bvh",
                                    "LeftShoulder,LeftElbow,LeftWrist,RightKnee", 4},
                      ExportedBasis{&kBandaiBasis, "basis/bandai.etb", "bandai/dataset-1_bye_normal_001.bvh",
                                    "Shoulder_L,UpperArm_L,LowerArm_L,LowerLeg_R", 1}));

}  // namespace
