// The choices track and eigentrackd share: settings by name, the basis,
// the completion method for a video's rate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "eigentrack/bvh.hpp"
#include "eigentrack/builtin_basis.hpp"
#include "eigentrack/tracking_setup.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;

TEST(TrackerSetting, SetsFieldsByTheirDocumentedNames)
{
    TrackerConfig config;
    ASSERT_TRUE(applyTrackerSetting(config, "texture_weight", 0.25));
    ASSERT_TRUE(applyTrackerSetting(config, "iterations2", 9));
    ASSERT_TRUE(applyTrackerSetting(config, "hide_frames", 4));
    EXPECT_FLOAT_EQ(config.textureWeight, 0.25f);
    EXPECT_EQ(config.iterations[2], 9);
    EXPECT_EQ(config.hideFrames, 4);
    EXPECT_STREQ(applyTrackerSetting(config, "texture_wieght", 1).message(), "unknown tracker setting 'texture_wieght'");
    EXPECT_STREQ(applyTrackerSetting(config, "iterations7", 1).message(), "unknown tracker setting 'iterations7'");
    int n = 0;
    bool sawOccluderMemory = false;
    for (const char *const *name = trackerSettingNames(); *name; ++name, ++n)
        sawOccluderMemory |= !std::strcmp(*name, "occluder_memory_frames");
    EXPECT_GT(n, 30);
    EXPECT_TRUE(sawOccluderMemory);
}

TEST(CompletionSetting, SetsOptionsByTheirDocumentedKeys)
{
    CompletionOptions options;
    ASSERT_TRUE(applyCompletionSetting(options, "r", 0.5));
    ASSERT_TRUE(applyCompletionSetting(options, "obs-var", 1e-3));
    ASSERT_TRUE(applyCompletionSetting(options, "learn-dynamics", 0));
    ASSERT_TRUE(applyCompletionSetting(options, "adaptive", 1));
    EXPECT_EQ(options.meanReversion, 0.5);
    EXPECT_EQ(options.observationVariance, 1e-3);
    EXPECT_FALSE(options.learnDynamics);
    EXPECT_TRUE(options.adaptive);
    EXPECT_STREQ(applyCompletionSetting(options, "adaptive", 0.5).message(),
                 "completion setting 'adaptive' is 0 or 1, not 0.5");
    EXPECT_EQ(std::string(applyCompletionSetting(options, "obs_var", 1).message())
                  .rfind("unknown completion setting 'obs_var' (r, obs-var,", 0),
              0u);
    EXPECT_FALSE(applyCompletionSetting(options, "r", std::nan("")));
    EXPECT_EQ(options.meanReversion, 0.5);
}

TEST(ChooseBasis, TheBuiltInsFitCmuAndBandaiButNoOtherSkeleton)
{
    auto basis = std::make_unique<EigenBasis>();
    BvhReader cmu, bandai, other;
    ASSERT_TRUE(cmu.open(test::dataPath("cmu/131_01.bvh").c_str()));
    ASSERT_TRUE(bandai.open(test::dataPath("bandai/dataset-1_bye_normal_001.bvh").c_str()));
    static const char kArm[] = "HIERARCHY\nROOT Shoulder\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
                               "Zrotation Xrotation Yrotation\n JOINT Elbow\n {\n  OFFSET 0 -30 0\n  CHANNELS 3 "
                               "Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 -25 0\n  }\n }\n}\n"
                               "MOTION\nFrames: 0\nFrame Time: 0.0333333\n";
    ASSERT_TRUE(other.openMemory(kArm, sizeof kArm - 1, "arm.bvh"));
    bool usable = false;
    const char *note = "unset";
    ASSERT_TRUE(chooseBasis(nullptr, cmu.skeleton(), *basis, usable, &note));
    EXPECT_TRUE(usable);
    EXPECT_EQ(note, nullptr);
    EXPECT_EQ(basis->jointCount(), builtinBasisTables(0).jointCount);
    EXPECT_STREQ(basis->jointName(0), "LeftHip");
    ASSERT_TRUE(chooseBasis("builtin", bandai.skeleton(), *basis, usable, &note));
    EXPECT_TRUE(usable);
    EXPECT_EQ(note, nullptr);
    EXPECT_EQ(basis->jointCount(), builtinBasisTables(1).jointCount);
    EXPECT_TRUE(basis->layoutFor(bandai.skeleton()));
    ASSERT_TRUE(chooseBasis(nullptr, other.skeleton(), *basis, usable, &note));
    EXPECT_FALSE(usable);
    EXPECT_STREQ(note, "no built-in basis (CMU 131, Bandai dataset 1) fits the skeleton");
    // A file asked for by name must fit.
    const std::string cmuFile = test::dataPath("basis/cmu.etb");
    const Status wrong = chooseBasis(cmuFile.c_str(), bandai.skeleton(), *basis, usable, &note);
    EXPECT_EQ(std::string(wrong.message()), cmuFile + ": basis does not fit this skeleton: skeleton has no joint 'LeftHip'");
}

TEST(BuiltinBasis, NamesAndIndicesOutOfRange)
{
    EXPECT_STREQ(builtinBasisName(0), "CMU 131");
    EXPECT_STREQ(builtinBasisName(1), "Bandai dataset 1");
    EXPECT_EQ(&builtinBasisTables(kBuiltinBases), &builtinBasisTables(0));
    EXPECT_EQ(&builtinBasisTables(-1), &builtinBasisTables(0));
}

TEST(DefaultCompletionMethod, TemporalUnlessTheRatesDoNotStep)
{
    auto basis = std::make_unique<EigenBasis>();
    ASSERT_TRUE(EigenBasis::fromTables(builtinBasisTables(0), *basis));
    ASSERT_EQ(basis->frameRate(), 30.0);
    EXPECT_EQ(defaultCompletionMethod(false, basis.get(), 30.0), CompletionMethod::Temporal);
    EXPECT_EQ(defaultCompletionMethod(false, basis.get(), 15.0), CompletionMethod::Temporal);  // two steps a frame
    EXPECT_EQ(defaultCompletionMethod(false, basis.get(), 25.0), CompletionMethod::Regularised);
    EXPECT_EQ(defaultCompletionMethod(false, basis.get(), 60.0), CompletionMethod::Regularised);
    EXPECT_EQ(defaultCompletionMethod(true, basis.get(), 30.0), CompletionMethod::Paper);
    EXPECT_EQ(defaultCompletionMethod(false, nullptr, 25.0), CompletionMethod::Temporal);
}

}  // namespace
