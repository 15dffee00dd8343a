// The choices track and eigentrackd share: settings by name, the basis,
// the completion method for a video's rate.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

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

TEST(ChooseBasis, TheBuiltInFitsCmuButNotBandai)
{
    auto basis = std::make_unique<EigenBasis>();
    BvhReader cmu, bandai;
    ASSERT_TRUE(cmu.open(test::dataPath("cmu/131_01.bvh").c_str()));
    ASSERT_TRUE(bandai.open(test::dataPath("bandai/dataset-1_bye_normal_001.bvh").c_str()));
    bool usable = false;
    const char *note = nullptr;
    ASSERT_TRUE(chooseBasis(nullptr, cmu.skeleton(), *basis, usable, &note));
    EXPECT_TRUE(usable);
    EXPECT_EQ(note, nullptr);
    ASSERT_TRUE(chooseBasis("builtin", bandai.skeleton(), *basis, usable, &note));
    EXPECT_FALSE(usable);
    EXPECT_STREQ(note, "the built-in basis (CMU 131) does not fit the skeleton");
    // A file asked for by name must fit.
    const std::string cmuFile = test::dataPath("basis/cmu.etb");
    const Status wrong = chooseBasis(cmuFile.c_str(), bandai.skeleton(), *basis, usable, &note);
    EXPECT_EQ(std::string(wrong.message()), cmuFile + ": basis does not fit this skeleton: skeleton has no joint 'LeftHip'");
}

TEST(DefaultCompletionMethod, TemporalUnlessTheRatesDoNotStep)
{
    auto basis = std::make_unique<EigenBasis>();
    ASSERT_TRUE(EigenBasis::fromTables(builtinBasisTables(), *basis));
    ASSERT_EQ(basis->frameRate(), 30.0);
    EXPECT_EQ(defaultCompletionMethod(false, basis.get(), 30.0), CompletionMethod::Temporal);
    EXPECT_EQ(defaultCompletionMethod(false, basis.get(), 15.0), CompletionMethod::Temporal);  // two steps a frame
    EXPECT_EQ(defaultCompletionMethod(false, basis.get(), 25.0), CompletionMethod::Regularised);
    EXPECT_EQ(defaultCompletionMethod(false, basis.get(), 60.0), CompletionMethod::Regularised);
    EXPECT_EQ(defaultCompletionMethod(true, basis.get(), 30.0), CompletionMethod::Paper);
    EXPECT_EQ(defaultCompletionMethod(false, nullptr, 25.0), CompletionMethod::Temporal);
}

}  // namespace
