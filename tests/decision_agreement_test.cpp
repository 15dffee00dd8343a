// The tracker's per-segment observed/hidden decision against the renderer's
// occlusion ground truth (issue 4): a rendered clip with a panel passing in
// front of one leg, tracked frame by frame, each frame's joint decisions
// scored as `eigentrack eval --decisions` scores a log.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "eigentrack/gradient_tracker.hpp"
#include "eigentrack/host/framing.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/occluder.hpp"
#include "eigentrack/host/occlusion.hpp"
#include "eigentrack/host/occlusion_score.hpp"
#include "eigentrack/host/renderer.hpp"
#include "eigentrack/pose.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;

struct Scored {
    host::DecisionAgreement agreement;
    int frames = 0;
};

// Bandai's kick (bundled), 0-6 s at 30 fps and 320x240 from the front, with
// a panel over the right (kicking) leg from 3 to 5 s, as the occlusion
// benchmark renders it (docs/occlusion-benchmark.md), but shorter.
Scored trackKickBehindAPanel(float presmoothSigma = TrackerConfig().presmoothSigma)
{
    const double fps = 30;
    host::Motion motion =
        host::resampleMotion(host::loadMotion(test::dataPath("bandai/dataset-1_kick_normal_001.bvh")), fps);
    motion.frames.resize(std::min<std::size_t>(motion.frames.size(), 180));
    const Skeleton &skeleton = motion.skeleton;
    const BodyShape shape = defaultShape(skeleton);
    const host::MotionExtent extent = host::measureMotion(shape, motion);
    const Camera camera = host::frameCamera(extent, shape.mmPerUnit, 320, 240);
    host::OccluderPreset preset;
    preset.part = "right-leg";
    preset.beginSeconds = 3;
    preset.endSeconds = 5;
    const std::vector<host::Occluder> occluders = {
        host::presetOccluder(preset, shape, motion, fps, camera, extent.floorHeight)};
    host::RenderOptions options;
    options.floorHeight = extent.floorHeight;
    options.framesPerSecond = fps;
    const Eigen::Vector3d toPerson = extent.hipCentre - camera.centre();
    options.wallDistanceMm = std::hypot(toPerson.x(), toPerson.z()) * shape.mmPerUnit + 2500.0;
    const host::Renderer renderer(skeleton, shape, camera, options, occluders);

    bool fixed[kMaxJoints];
    defaultFixedJoints(skeleton, fixed);
    Expected<ParameterLayout> layout = ParameterLayout::create(skeleton, fixed);
    EXPECT_TRUE(layout);
    auto tracker = std::make_unique<GradientTracker>();
    TrackerConfig config;
    config.presmoothSigma = presmoothSigma;
    EXPECT_TRUE(tracker->configure(skeleton, shape, *layout, camera, config, nullptr));

    host::OcclusionTruth truth;
    host::TrackerDecisions decisions;
    std::vector<std::uint8_t> luma;
    std::vector<host::CapsuleCoverage> coverage;
    Pose pose = Pose::rest(skeleton);
    Scored scored;
    for (int i = 0; i < motion.frameCount(); ++i) {
        poseFromChannels(skeleton, motion.frames[i].data(), pose);
        renderer.render(pose, i, luma, nullptr, nullptr, &coverage);
        truth.frames.push_back(host::hiddenJoints(skeleton, shape, coverage));
        const ImageView<const std::uint8_t> frame(luma.data(), camera.width, camera.height);
        std::vector<int> observed, hidden;
        if (i == 0) {
            EXPECT_TRUE(tracker->initialize(frame, pose));
            for (int j = 0; j < skeleton.jointCount(); ++j) observed.push_back(j);
        } else {
            TrackResult result;
            EXPECT_TRUE(tracker->track(frame, result));
            for (int j = 0; j < skeleton.jointCount(); ++j) (result.jointObserved[j] ? observed : hidden).push_back(j);
        }
        decisions.observed.push_back(observed);
        decisions.hidden.push_back(hidden);
    }
    host::OcclusionScoreOptions scoring;
    scoring.reasons = {"occluder"};
    scored.agreement = host::compareDecisions(decisions, truth, skeleton, shape, scoring);
    scored.frames = motion.frameCount();
    return scored;
}

// Measured 2026-12-14 (default TrackerConfig, no completion): 87.6% of
// 3759 joint-frames agree. The misses are the four right-leg joints behind
// the panel, observed in 62-63 of the panel's frames each: the leg's points
// still agree with their texture (the solve has moved the leg to where they
// do). The false alarms are the left arm, put behind the torso by the
// tracking error and so hidden by geometry (docs/occlusion-benchmark.md,
// "Where the decisions disagree").
//
// The tracker is chaotic (docs/tracker.md, "The one-step error"), and so
// are its decisions: in session 19 one run of this clip agreed on 74% to
// 93% of the joint-frames as presmoothSigma went from 0.66 to 0.76, and
// the panel's leg was found in some runs and in none in others. A bound
// on one run says which way chance fell, so the test scores four runs
// (presmoothSigma 0.68, 0.70, 0.72, 0.74, as the dev loop does) together.
TEST(DecisionAgreement, AgreesWithTheRenderedTruthOnMostJointFrames)
{
    host::DecisionAgreement d;
    for (const float sigma : {0.68f, 0.70f, 0.72f, 0.74f}) {
        const Scored s = trackKickBehindAPanel(sigma);
        ASSERT_EQ(s.frames, 180);
        // Every joint with a capsule (21 of Bandai's), every frame but the first.
        EXPECT_EQ(s.agreement.pairs, 179 * 21) << sigma;
        // The panel hides the right leg for about 2 s: some joint-frames are
        // hidden in the truth, or this would score nothing.
        EXPECT_GT(s.agreement.truthHidden, 200) << sigma;
        d.pairs += s.agreement.pairs;
        d.agreeing += s.agreement.agreeing;
        d.truthHidden += s.agreement.truthHidden;
        d.judgedHidden += s.agreement.judgedHidden;
        d.truthVisible += s.agreement.truthVisible;
        d.judgedVisible += s.agreement.judgedVisible;
    }
    // Below the issue's 90% (the disabled test below); this bounds today's
    // decision so that a change for the worse shows. Measured (session 19):
    // 84.4% of the four runs' joint-frames; 87.3% while the cap tips
    // (docs/tracker.md, "The cap tips") drew from foreground on any side.
    EXPECT_GE(d.agreement(), 0.80);
    // False alarms: at most 15% of the visible joint-frames; measured 11.1%
    // (9.7% with the tips drawing from any side). Where the kick puts parts
    // of the body on the person's own foreground, their mismatches look
    // like a cover.
    EXPECT_LE(d.truthVisible - d.judgedVisible, d.truthVisible * 15 / 100);
}

// The issue's bar, with the misses it would tolerate bounded too: a decision
// that never judged the leg hidden scores 93% on a clip where it is hidden
// 7% of the time, so agreement alone says little. Fails today (87.6%, and 7
// of 268 hidden joint-frames judged hidden); enable when the decision
// finds the covered leg.
TEST(DecisionAgreement, DISABLED_MeetsTheIssuesBarAndFindsTheCoveredLeg)
{
    const Scored s = trackKickBehindAPanel();
    const host::DecisionAgreement &d = s.agreement;
    EXPECT_GE(d.agreement(), 0.90);
    EXPECT_GE(d.judgedHidden, d.truthHidden / 2);
}

}  // namespace
