#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <string>

#include "eigentrack/host/body_parts.hpp"
#include "eigentrack/host/framing.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/occluder.hpp"
#include "eigentrack/host/occluder_border.hpp"
#include "eigentrack/host/occlusion.hpp"
#include "eigentrack/host/renderer.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

constexpr double kPi = 3.14159265358979323846;

host::PlacedOccluder box(const Eigen::Vector3d &centre, const Eigen::Vector3d &halfSize, double yaw = 0)
{
    host::Occluder o;
    o.halfSize = halfSize;
    o.yawRad = yaw;
    o.path = {{0.0, centre}};
    return host::placeOccluder(o, 0.0);
}

std::string messageOf(const std::function<void()> &f)
{
    try {
        f();
    } catch (const std::exception &e) {
        return e.what();
    }
    return "(no exception)";
}

}  // namespace

TEST(Occluder, RayEntersTheNearestFace)
{
    const host::PlacedOccluder b = box({0, 0, -500}, {50, 40, 10});
    double t = 0;
    Eigen::Vector3d normal, local;
    ASSERT_TRUE(host::intersectRayBox(Eigen::Vector3d::Zero(), {0, 0, -1}, b, 0.0, t, &normal, &local));
    EXPECT_DOUBLE_EQ(t, 490.0);
    EXPECT_TRUE(normal.isApprox(Eigen::Vector3d(0, 0, 1)));
    EXPECT_TRUE(local.isApprox(Eigen::Vector3d(0, 0, 10)));
    // Beside it (x = 60 > 50 at that depth) the ray misses.
    EXPECT_FALSE(host::intersectRayBox({60, 0, 0}, {0, 0, -1}, b, 0.0, t));
    // From inside, no face is seen.
    EXPECT_FALSE(host::intersectRayBox({0, 0, -500}, {0, 0, -1}, b, 0.0, t));
    // Turned by 90° about Y, its 50-unit half-width faces the camera.
    ASSERT_TRUE(host::intersectRayBox(Eigen::Vector3d::Zero(), {0, 0, -1}, box({0, 0, -500}, {50, 40, 10}, kPi / 2),
                                      0.0, t, &normal));
    EXPECT_NEAR(t, 450.0, 1e-9);
    EXPECT_NEAR(normal.z(), 1.0, 1e-12);
}

TEST(Occluder, PathIsLinearBetweenKeysAndHeldOutside)
{
    host::Occluder o;
    o.path = {{1.0, {0, 0, 0}}, {3.0, {20, 0, -10}}, {4.0, {20, 5, -10}}};
    EXPECT_TRUE(o.centreAt(0.0).isApprox(Eigen::Vector3d(0, 0, 0)));
    EXPECT_TRUE(o.centreAt(2.0).isApprox(Eigen::Vector3d(10, 0, -5)));
    EXPECT_TRUE(o.centreAt(3.5).isApprox(Eigen::Vector3d(20, 2.5, -10)));
    EXPECT_TRUE(o.centreAt(9.0).isApprox(Eigen::Vector3d(20, 5, -10)));
}

TEST(Occluder, PresetTextIsParsedAndCheckedExactly)
{
    const host::OccluderPreset p = host::parseOccluderPreset("both-legs:2.5-4.5:checks");
    EXPECT_EQ(p.part, "both-legs");
    EXPECT_EQ(p.beginSeconds, 2.5);
    EXPECT_EQ(p.endSeconds, 4.5);
    EXPECT_EQ(p.texture, host::OccluderTexture::Checks);
    EXPECT_EQ(host::parseOccluderPreset("left-leg:2-4").texture, host::OccluderTexture::Stripes);

    EXPECT_EQ(messageOf([] { host::parseOccluderPreset("leg:2-4"); }),
              "unknown body mask 'leg' (known: left-arm, right-arm, left-leg, right-leg, both-arms, both-legs, "
              "head-neck)");
    EXPECT_EQ(messageOf([] { host::parseOccluderPreset("left-leg:4-2"); }),
              "occluder 'left-leg:4-2': the window must be BEGIN-END seconds with 0 <= BEGIN < END");
    EXPECT_EQ(messageOf([] { host::parseOccluderPreset("left-leg:2"); }),
              "occluder 'left-leg:2': the window must be BEGIN-END seconds, e.g. 2-4");
    EXPECT_EQ(messageOf([] { host::parseOccluderPreset("left-leg:2-4x"); }),
              "occluder 'left-leg:2-4x': END '4x' is not a number");
    EXPECT_EQ(messageOf([] { host::parseOccluderPreset("left-leg:2-4:plaid"); }),
              "occluder texture must be stripes, checks or noise, not 'plaid'");
    EXPECT_EQ(messageOf([] { host::parseOccluderPreset("left-leg"); }),
              "occluder 'left-leg' must be PART:BEGIN-END[:TEXTURE], e.g. left-leg:2-4");
}

TEST(Occluder, SpecFileRoundTripsAndNamesTheBadMember)
{
    const std::string dir = test::makeTempDir("occluder-spec");
    const std::string good = test::writeFile(dir + "/good.json", R"({"occluders": [
  {"preset": "left-arm", "begin": 1, "end": 2.5, "texture": "noise", "enter": "right"},
  {"name": "board", "size": [80, 100, 4], "yaw_deg": 90, "texture": "checks", "period_mm": 90,
   "path": [{"t": 0, "centre": [-200, 50, 100]}, {"t": 3, "centre": [200, 50, 100]}]}
]}
)");
    const host::OccluderSpec spec = host::loadOccluderSpec(good);
    ASSERT_EQ(spec.presets.size(), 1u);
    EXPECT_EQ(spec.presets[0].part, "left-arm");
    EXPECT_EQ(spec.presets[0].endSeconds, 2.5);
    EXPECT_TRUE(spec.presets[0].fromRight);
    EXPECT_EQ(spec.presets[0].texture, host::OccluderTexture::Noise);
    ASSERT_EQ(spec.boxes.size(), 1u);
    EXPECT_EQ(spec.boxes[0].name, "board");
    EXPECT_TRUE(spec.boxes[0].halfSize.isApprox(Eigen::Vector3d(40, 50, 2)));
    EXPECT_NEAR(spec.boxes[0].yawRad, kPi / 2, 1e-15);
    EXPECT_EQ(spec.boxes[0].periodMm, 90);
    EXPECT_TRUE(spec.boxes[0].centreAt(1.5).isApprox(Eigen::Vector3d(0, 50, 100)));

    // What the render folder gets back reads as the same boxes.
    host::saveOccluders(dir + "/saved.json", spec.boxes);
    const host::OccluderSpec again = host::loadOccluderSpec(dir + "/saved.json");
    ASSERT_EQ(again.boxes.size(), 1u);
    EXPECT_EQ(again.boxes[0].halfSize, spec.boxes[0].halfSize);
    EXPECT_EQ(again.boxes[0].yawRad, spec.boxes[0].yawRad);
    EXPECT_EQ(again.boxes[0].path[1].centre, spec.boxes[0].path[1].centre);
    EXPECT_EQ(again.boxes[0].texture, host::OccluderTexture::Checks);

    const std::string noSize = test::writeFile(dir + "/nosize.json",
                                               "{\"occluders\": [\n  {\"path\": [{\"t\": 0, \"centre\": [0, 0, 0]}]}\n]}\n");
    EXPECT_EQ(messageOf([&] { host::loadOccluderSpec(noSize); }), noSize + ":2:3: missing 'occluders[0].size'");
    const std::string backwards = test::writeFile(
        dir + "/backwards.json",
        "{\"occluders\": [{\"size\": [1, 1, 1],\n \"path\": [{\"t\": 2, \"centre\": [0, 0, 0]}, {\"t\": 1, \"centre\": [0, 0, 0]}]}]}\n");
    EXPECT_EQ(messageOf([&] { host::loadOccluderSpec(backwards); }),
              backwards + ":2:48: 'occluders[0].path[1].t' must be later than the key before");
    const std::string badPart = test::writeFile(dir + "/part.json",
                                                "{\"occluders\": [{\"preset\": \"tail\", \"begin\": 1, \"end\": 2}]}\n");
    EXPECT_EQ(messageOf([&] { host::loadOccluderSpec(badPart); }),
              badPart + ":1:27: 'occluders[0].preset' unknown body mask 'tail' (known: left-arm, right-arm, left-leg, "
                        "right-leg, both-arms, both-legs, head-neck)");
}

// A preset panel on a real walk: in every frame of its window it hides the
// part it was made for, and before it slides in it hides nothing.
TEST(Occluder, PresetHidesThePartOverItsWindow)
{
    host::Motion motion = host::resampleMotion(host::loadMotion(test::dataPath("cmu/131_01.bvh")), 30);
    motion.frames.resize(90);
    Expected<BodyShape> shape = loadShape(test::dataPath("cmu/shape.json").c_str(), motion.skeleton);
    ASSERT_TRUE(shape.isOk()) << shape.status().message();
    const Camera camera = host::frameCameraForMotion(*shape, motion, 160, 120);
    const host::MotionExtent extent = host::measureMotion(*shape, motion);
    host::OccluderPreset preset = host::parseOccluderPreset("both-legs:1.5-2.5");
    const host::Occluder panel = host::presetOccluder(preset, *shape, motion, 30, camera, extent.floorHeight);
    ASSERT_EQ(panel.path.size(), 4u);
    EXPECT_DOUBLE_EQ(panel.path[0].seconds, 1.0);
    EXPECT_DOUBLE_EQ(panel.path[3].seconds, 3.0);
    // It stands on the floor.
    EXPECT_NEAR(panel.path[1].centre.y() - panel.halfSize.y(), extent.floorHeight, 1e-9);

    host::RenderOptions options;
    options.floorHeight = extent.floorHeight;
    options.samplesPerAxis = 2;
    const host::Renderer renderer(motion.skeleton, *shape, camera, options, {panel});
    const std::vector<int> legs = host::bodyMaskJoints(motion.skeleton, host::bodyMaskByName("both-legs"));
    std::vector<std::uint8_t> luma;
    std::vector<host::CapsuleCoverage> coverage;
    Pose pose = Pose::rest(motion.skeleton);
    for (int frame : {15, 45, 60, 75}) {
        poseFromChannels(motion.skeleton, motion.frames[frame].data(), pose);
        renderer.render(pose, frame, luma, nullptr, nullptr, &coverage);
        std::vector<int> behindPanel;
        for (const host::HiddenJoint &h : host::hiddenJoints(motion.skeleton, *shape, coverage))
            if (h.why == "occluder") behindPanel.push_back(h.joint);
        if (frame == 15) {
            EXPECT_TRUE(behindPanel.empty()) << "before the panel slides in";
            continue;
        }
        // Every leg joint with a capsule is behind the panel (a swinging
        // hand may be too).
        for (int j : legs)
            for (int k = 0; k < shape->count; ++k)
                if (shape->capsules[k].joint == j) {
                    EXPECT_NE(std::find(behindPanel.begin(), behindPanel.end(), j), behindPanel.end())
                        << motion.skeleton.joint(j).name << " in frame " << frame;
                    break;
                }
    }
}

TEST(FrameCut, TextIsParsedAndCheckedExactly)
{
    const host::FrameCut cut = host::parseFrameCut("right:left-arm:1-2.5");
    EXPECT_EQ(cut.edge, host::ImageEdge::Right);
    EXPECT_EQ(cut.part, "left-arm");
    EXPECT_EQ(cut.endSeconds, 2.5);
    EXPECT_EQ(messageOf([] { host::parseFrameCut("under:both-legs:1-2"); }),
              "frame cut 'under:both-legs:1-2': EDGE must be bottom, top, left or right, not 'under'");
    EXPECT_EQ(messageOf([] { host::parseFrameCut("bottom:both-legs"); }),
              "frame cut 'bottom:both-legs' must be EDGE:PART:BEGIN-END, e.g. bottom:both-legs:11-14");
    EXPECT_EQ(messageOf([] { host::parseFrameCut("bottom:both-legs:3-3"); }),
              "frame cut 'bottom:both-legs:3-3': the window must have 0 <= BEGIN < END");
}

// A person who steps toward the camera and back: the fitted focal length
// cuts the legs exactly while they are near.
TEST(FrameCut, LegsLeaveTheBottomOnlyWhileThePersonIsNear)
{
    host::Motion motion = host::resampleMotion(host::loadMotion(test::dataPath("cmu/131_01.bvh")), 30);
    const Skeleton &skeleton = motion.skeleton;
    const std::vector<double> still = motion.frames[0];
    motion.frames.assign(60, still);
    Expected<BodyShape> shape = loadShape(test::dataPath("cmu/shape.json").c_str(), skeleton);
    ASSERT_TRUE(shape.isOk());
    host::FramingOptions framing;
    framing.distanceMm = 3500;
    framing.focalPx = 300;
    const Camera base = host::frameCameraForMotion(*shape, motion, 160, 120, framing);
    // Frames 20 to 39 stand 1.5 m nearer the camera (the root's X and Z
    // position channels), the rest where they were.
    int xChannel = -1, zChannel = -1;
    for (int c = 0; c < skeleton.joint(0).channelCount; ++c) {
        if (skeleton.joint(0).channels[c] == Channel::Xposition) xChannel = skeleton.joint(0).firstChannel + c;
        if (skeleton.joint(0).channels[c] == Channel::Zposition) zChannel = skeleton.joint(0).firstChannel + c;
    }
    ASSERT_GE(xChannel, 0);
    ASSERT_GE(zChannel, 0);
    Eigen::Vector3d toward = base.centre() - Eigen::Vector3d(still[xChannel], 0, still[zChannel]);
    toward.y() = 0;
    toward = toward.normalized() * (1500 / shape->mmPerUnit);
    for (int f = 20; f < 40; ++f) {
        motion.frames[f][xChannel] += toward.x();
        motion.frames[f][zChannel] += toward.z();
    }

    const host::FrameCutFit fit = host::fitFrameCut(host::parseFrameCut("bottom:both-legs:0.66-1.3"), *shape, motion,
                                                    30, base);
    EXPECT_EQ(fit.windowFrames, 20);
    EXPECT_EQ(fit.windowCut, 20);
    EXPECT_EQ(fit.otherCut, 0);
    EXPECT_EQ(fit.camera.cx, base.cx);
    EXPECT_EQ(fit.camera.R, base.R);

    // The renderer's coverage agrees: the leg joints are out of frame near,
    // in frame far.
    const host::Renderer renderer(skeleton, *shape, fit.camera);
    std::vector<std::uint8_t> luma;
    std::vector<host::CapsuleCoverage> coverage;
    Pose pose = Pose::rest(skeleton);
    // The thigh (LeftHip's capsule): the shin may be cut when far as well.
    const int leftThigh = skeleton.find("LeftHip");
    for (int frame : {5, 30}) {
        poseFromChannels(skeleton, motion.frames[frame].data(), pose);
        renderer.render(pose, frame, luma, nullptr, nullptr, &coverage);
        bool out = false;
        for (const host::HiddenJoint &h : host::hiddenJoints(skeleton, *shape, coverage))
            if (h.joint == leftThigh && h.why == "out-of-frame") out = true;
        EXPECT_EQ(out, frame == 30) << "frame " << frame;
    }
    EXPECT_EQ(messageOf([&] { host::fitFrameCut(host::parseFrameCut("top:both-legs:0.7-1.3"), *shape, motion, 30, base); })
                  .rfind("frame cut: the both-legs does not reach past the camera's axis toward the top edge", 0),
              0u);
}
