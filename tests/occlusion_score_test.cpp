#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include "eigentrack/host/occlusion_score.hpp"
#include "skeleton_builder.hpp"
#include "test_data.hpp"

using namespace eigentrack;
using eigentrack::test::joint;
using namespace eigentrack::host;
using eigentrack::test::makeTempDir;
using eigentrack::test::writeFile;

namespace {

// Hips with a Knee below: the knee is hidden by an occluder in frames 2-3
// and comes back within 30 mm two frames after it shows again.
struct Case {
    Skeleton skeleton;
    Evaluation evaluation;
    OcclusionTruth occlusion;

    Case()
    {
        EXPECT_TRUE(skeleton.addJoint(joint("Hips", -1)).isOk());
        EXPECT_TRUE(skeleton.addJoint(joint("Knee", 0)).isOk());
        evaluation.points = {{"Hips", 0, false}, {"Knee", 1, false}, {"Knee_end", 1, true}};
        const double knee[7] = {10, 10, 80, 90, 60, 40, 20};
        for (int f = 0; f < 7; ++f) {
            FrameErrors e;
            e.frame = f;
            e.time = f / 10.0;
            e.positionMm = {5, knee[f], knee[f] + 1};
            e.rootAlignedMm = {0, knee[f] - 5, knee[f] - 4};
            evaluation.frames.push_back(e);
        }
        occlusion.frames.resize(7);
        for (int f : {2, 3}) occlusion.frames[f].push_back({1, "occluder", 0.1});
        occlusion.frames[5].push_back({0, "self", 0.2});
    }
};

}  // namespace

TEST(OcclusionScore, SplitsTheErrorIntoHiddenAndVisiblePointFrames)
{
    Case c;
    OcclusionScoreOptions options;
    options.reasons = {"occluder"};
    const OcclusionScore s = scoreOcclusion(c.evaluation, c.occlusion, options);
    // Knee and its End Site in frames 2 and 3.
    EXPECT_EQ(s.hiddenPairs, 4);
    EXPECT_DOUBLE_EQ(s.hiddenMpjpeMm, (80 + 81 + 90 + 91) / 4.0);
    EXPECT_DOUBLE_EQ(s.hiddenRootAlignedMm, (75 + 76 + 85 + 86) / 4.0);
    EXPECT_EQ(s.visiblePairs, 21 - 4);
    // Hips 0 in all 7 frames; the Knee and its End Site in frames 0, 1, 4, 5 and 6.
    EXPECT_DOUBLE_EQ(s.visibleRootAlignedMm, ((5 + 5 + 55 + 35 + 15) + (6 + 6 + 56 + 36 + 16)) / 17.0);
}

TEST(OcclusionScore, TimesTheReacquisitionFromTheFrameThePartShowsAgain)
{
    Case c;
    OcclusionScoreOptions options;
    options.reasons = {"occluder"};
    const OcclusionScore s = scoreOcclusion(c.evaluation, c.occlusion, options);
    // Shows again at frame 4 (60 mm), within 30 mm at frame 6.
    EXPECT_EQ(s.episodes, 1);
    EXPECT_EQ(s.reacquired, 1);
    EXPECT_NEAR(s.meanReacquireSeconds, 0.2, 1e-12);
    EXPECT_NEAR(s.maxReacquireSeconds, 0.2, 1e-12);
    options.reacquiredMm = 15;
    EXPECT_EQ(scoreOcclusion(c.evaluation, c.occlusion, options).reacquired, 0);
}

TEST(OcclusionScore, OnlyTheChosenReasonsCountAsHidden)
{
    Case c;
    OcclusionScoreOptions options;  // every reason: the Hips' self-occlusion in frame 5 too
    const OcclusionScore s = scoreOcclusion(c.evaluation, c.occlusion, options);
    EXPECT_EQ(s.hiddenPairs, 5);
    EXPECT_EQ(s.episodes, 2);
}

TEST(TrackerDecisions, ComparesTheLogWithTheTruthJointByJoint)
{
    Case c;
    BodyShape shape;
    shape.count = 1;
    shape.capsules[0].joint = 1;  // only the Knee has a capsule: the Hips are not judged
    const std::string dir = makeTempDir("occlusion_score");
    std::string log;
    for (int f = 0; f < 7; ++f) {
        const bool hidden = f == 3 || f == 4;  // one frame late
        log += "{\"frame\":" + std::to_string(f) + ",\"observed\":[\"Hips\"" + (hidden ? "" : ",\"Knee\"") +
               "],\"completed\":[" + (hidden ? "\"Knee\"" : "") + "]}\n";
    }
    const TrackerDecisions decisions = loadTrackerDecisions(writeFile(dir + "/track.jsonl", log), c.skeleton);
    ASSERT_EQ(decisions.observed.size(), 7u);
    const DecisionAgreement d = compareDecisions(decisions, c.occlusion, c.skeleton, shape, OcclusionScoreOptions{});
    EXPECT_EQ(d.pairs, 6);  // frames 1-6, the Knee only
    EXPECT_EQ(d.truthHidden, 2);
    EXPECT_EQ(d.judgedHidden, 1);   // frame 3
    EXPECT_EQ(d.truthVisible, 4);
    EXPECT_EQ(d.judgedVisible, 3);  // frame 4 was judged hidden too late
    EXPECT_EQ(d.agreeing, 4);
    // Where they disagree: the Knee, once each way; the miss is the occluder's.
    ASSERT_EQ(d.falseObserved.size(), 2u);
    EXPECT_EQ(d.falseObserved[1], 1);  // frame 2
    EXPECT_EQ(d.falseHidden[1], 1);    // frame 4
    EXPECT_EQ(d.falseObserved[0] + d.falseHidden[0], 0);
    EXPECT_EQ(d.falseObservedOccluder, 1);
    EXPECT_EQ(d.falseObservedSelf + d.falseObservedOutOfFrame, 0);
}

TEST(TrackerDecisions, AJointCountsAsHiddenOnlyWhenNothingBelowItShows)
{
    Case c;
    BodyShape shape;
    shape.count = 2;
    shape.capsules[0].joint = 0;
    shape.capsules[1].joint = 1;
    c.occlusion.frames[2].push_back({0, "occluder", 0.1});  // Hips and Knee both hidden in frame 2
    c.occlusion.frames[4].push_back({0, "occluder", 0.1});  // Hips hidden, Knee showing in frame 4
    std::string log;
    for (int f = 0; f < 7; ++f)
        log += std::string("{\"observed\":[],\"completed\":[\"Hips\"]}\n");
    const TrackerDecisions decisions =
        loadTrackerDecisions(writeFile(makeTempDir("occlusion_score") + "/hips.jsonl", log), c.skeleton);
    const DecisionAgreement d = compareDecisions(decisions, c.occlusion, c.skeleton, shape, OcclusionScoreOptions{});
    EXPECT_EQ(d.pairs, 6);
    EXPECT_EQ(d.truthHidden, 1);  // frame 2 only: in frame 4 the Knee shows
    EXPECT_EQ(d.judgedHidden, 1);
}

TEST(TrackerDecisions, ALineWithoutTheListsNamesTheFileAndLine)
{
    Case c;
    const std::string path =
        writeFile(makeTempDir("occlusion_score") + "/bad.jsonl",
                  "{\"frame\":0,\"observed\":[],\"frozen\":[]}\n{\"frame\":1,\"observed\":[\"Hips\"]}\n");
    try {
        loadTrackerDecisions(path, c.skeleton);
        FAIL() << "no error";
    } catch (const std::runtime_error &e) {
        EXPECT_NE(std::string(e.what()).find(path + ":2: a log line needs the arrays"), std::string::npos) << e.what();
    }
}

TEST(TrackerDecisions, AnUnknownJointIsAnError)
{
    Case c;
    const std::string path = writeFile(makeTempDir("occlusion_score") + "/unknown.jsonl",
                                       "{\"frame\":0,\"observed\":[\"Elbow\"],\"completed\":[]}\n");
    try {
        loadTrackerDecisions(path, c.skeleton);
        FAIL() << "no error";
    } catch (const std::runtime_error &e) {
        EXPECT_EQ(std::string(e.what()), path + ":1: joint 'Elbow' is not in the skeleton");
    }
}
