// The tracker's ground-contact term (TrackerConfig::useFloorContact): the
// floor is the world's y = const plane through the lowest point of the
// initial pose, the lowest point of the body stays on it and nothing sinks
// below it. Checked on 2 s of rendered CMU 131_01 (the walker starts in
// place and sets off), with the term and without.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "eigentrack/gradient_tracker.hpp"
#include "eigentrack/host/evaluation.hpp"
#include "eigentrack/host/framing.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/renderer.hpp"
#include "eigentrack/pose.hpp"
#include "test_data.hpp"

namespace eigentrack {
namespace {

constexpr int kWidth = 320, kHeight = 240;

// World height of the body's lowest point: the bottom of the lowest capsule end sphere.
double lowestPoint(const BodyShape &shape, const WorldPose &world)
{
    double lowest = HUGE_VAL;
    for (int c = 0; c < shape.count; ++c) {
        const Capsule &capsule = shape.capsules[c];
        const RigidTransform &frame = world.joint[capsule.joint];
        lowest = std::min({lowest, frame.apply(capsule.a).y() - capsule.radius,
                           frame.apply(capsule.b).y() - capsule.radius});
    }
    return lowest;
}

struct ClipRun {
    double mpjpeMm = 0;
    double worstFloorGapMm = 0;  // largest |lowest point − floor| over the tracked frames
    double worstTruthGapMm = 0;  // the same for the true motion
};

ClipRun trackClip(bool floorContact)
{
    ClipRun run;
    host::Motion truth = host::resampleMotion(host::loadMotion(test::dataPath("cmu/131_01.bvh")), 30);
    truth.frames.resize(60);
    const Skeleton &skeleton = truth.skeleton;
    Expected<BodyShape> shape = loadShape(test::dataPath("cmu/shape.json").c_str(), skeleton);
    EXPECT_TRUE(shape.isOk()) << shape.status().message();
    if (!shape.isOk()) return run;
    const Camera camera = host::frameCameraForMotion(*shape, truth, kWidth, kHeight, host::FramingOptions());
    Expected<ParameterLayout> layout = ParameterLayout::create(skeleton);
    EXPECT_TRUE(layout.isOk()) << layout.status().message();
    if (!layout.isOk()) return run;
    TrackerConfig config;
    config.useFloorContact = floorContact;
    auto tracker = std::make_unique<GradientTracker>();
    const Status configured = tracker->configure(skeleton, *shape, *layout, camera, config, nullptr);
    EXPECT_TRUE(configured.isOk()) << configured.message();
    if (!configured.isOk()) return run;
    const host::Renderer renderer(skeleton, *shape, camera);

    host::Motion tracked = truth;
    std::vector<std::uint8_t> luma;
    double floor = 0;
    for (int f = 0; f < truth.frameCount(); ++f) {
        Pose pose = Pose::rest(skeleton);
        poseFromChannels(skeleton, truth.frames[f].data(), pose);
        WorldPose world;
        forwardKinematics(skeleton, pose, world);
        renderer.render(pose, f, luma);
        const ImageView<const std::uint8_t> frame(luma.data(), kWidth, kHeight);
        if (f == 0) {
            floor = lowestPoint(*shape, world);
            const Status st = tracker->initialize(frame, pose);
            EXPECT_TRUE(st.isOk()) << st.message();
            if (!st.isOk()) return run;
        } else {
            TrackResult result;
            const Status st = tracker->track(frame, result);
            EXPECT_TRUE(st.isOk()) << "frame " << f << ": " << st.message();
            if (!st.isOk()) return run;
        }
        const double mm = shape->mmPerUnit;
        run.worstFloorGapMm = std::max(run.worstFloorGapMm, std::fabs(lowestPoint(*shape, tracker->world()) - floor) * mm);
        run.worstTruthGapMm = std::max(run.worstTruthGapMm, std::fabs(lowestPoint(*shape, world) - floor) * mm);
        channelsFromPose(skeleton, tracker->pose(), truth.frames[f].data(), tracked.frames[f].data());
    }
    host::EvaluationOptions options;
    options.mmPerUnit = shape->mmPerUnit;
    run.mpjpeMm = host::evaluate(truth, tracked, options).mpjpeMm.mean;
    std::printf("floor contact %s: MPJPE %.1f mm, lowest point off the floor by at most %.1f mm (truth %.1f mm)\n",
                floorContact ? "on" : "off", run.mpjpeMm, run.worstFloorGapMm, run.worstTruthGapMm);
    return run;
}

// Measured when the term was added (December 2026, 320x240, with the
// gated root velocity of the same day): with it the lowest point stayed
// within 42.3 mm of the floor (the true motion's own lowest point wanders
// 46.7 mm: mocap toes and heels; a foot judged not observed gives no floor
// row), without it 103.6 mm. On this clip the MPJPE was 99.0 mm with it
// and 93.7 mm without (the term pays off later in the walk:
// docs/tracker.md). The bounds keep 1.5 times the measured figure, so
// that a regression fails and noise does not.
constexpr double kMeasuredGapWithFloorMm = 42.3;
constexpr double kMeasuredMpjpeWithFloorMm = 99.0;

TEST(GroundContact, HoldsTheLowestPointOnTheFloorOfTheInitialPose)
{
    const ClipRun with = trackClip(true);
    EXPECT_LT(with.worstFloorGapMm, 1.5 * kMeasuredGapWithFloorMm);
    EXPECT_LT(with.mpjpeMm, 1.5 * kMeasuredMpjpeWithFloorMm);
}

TEST(GroundContact, KeepsTheBodyCloserToTheFloorThanWithoutIt)
{
    const ClipRun with = trackClip(true), without = trackClip(false);
    EXPECT_LT(with.worstFloorGapMm, without.worstFloorGapMm);
}

}  // namespace
}  // namespace eigentrack
