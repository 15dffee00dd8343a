#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "eigentrack/host/occluder.hpp"
#include "eigentrack/host/occlusion.hpp"
#include "skeleton_builder.hpp"
#include "test_data.hpp"

using namespace eigentrack;
using eigentrack::test::joint;

namespace {

Capsule capsule(int joint, const Eigen::Vector3d &a, const Eigen::Vector3d &b, double radius)
{
    Capsule c;
    c.joint = joint;
    c.a = a;
    c.b = b;
    c.radius = radius;
    return c;
}

struct Scene {
    Skeleton skeleton;
    BodyShape shape;
    Camera camera;

    Scene()
    {
        EXPECT_TRUE(skeleton.addJoint(joint("Front", -1)).isOk());
        EXPECT_TRUE(skeleton.addJoint(joint("Behind", 0)).isOk());
        EXPECT_TRUE(skeleton.addJoint(joint("Away", 0)).isOk());
        EXPECT_TRUE(skeleton.addJoint(joint("Bare", 0)).isOk());  // no capsule: never listed
        shape.mmPerUnit = 1;
        // 500 mm ahead: u ∈ [120, 200], 16 px wide either side.
        shape.capsules[shape.count++] = capsule(0, {-100, 0, -500}, {100, 0, -500}, 40);
        // Behind it and smaller in the image: u ∈ [146, 174], 3 px wide.
        shape.capsules[shape.count++] = capsule(1, {-50, 0, -700}, {50, 0, -700}, 10);
        // Far to the right of the field of view.
        shape.capsules[shape.count++] = capsule(2, {5000, 0, -500}, {5100, 0, -500}, 40);
        camera.width = 320;
        camera.height = 240;
        camera.fx = camera.fy = 200;
        camera.cx = 160;
        camera.cy = 120;
        camera.R = Eigen::Vector3d(1, -1, -1).asDiagonal();
    }
};

}  // namespace

TEST(Occlusion, CoverageAndHiddenJoints)
{
    Scene scene;
    host::RenderOptions options;
    options.noiseSigma = 0;
    const host::Renderer renderer(scene.skeleton, scene.shape, scene.camera, options);
    std::vector<std::uint8_t> luma;
    std::vector<host::CapsuleCoverage> coverage;
    renderer.render(Pose::rest(scene.skeleton), 0, luma, nullptr, nullptr, &coverage);
    ASSERT_EQ(coverage.size(), 3u);

    EXPECT_EQ(coverage[0].inFrame, 1.0);
    EXPECT_EQ(coverage[0].visibleSamples, coverage[0].samples);
    // About the capsule's image area (80 × 32 px plus the caps) times 9 samples.
    EXPECT_NEAR(coverage[0].samples / 9.0, 80 * 32 + 3.14159 * 16 * 16, 80);
    EXPECT_EQ(coverage[1].inFrame, 1.0);
    EXPECT_GT(coverage[1].samples, 0);
    EXPECT_EQ(coverage[1].visibleSamples, 0);
    EXPECT_EQ(coverage[2].inFrame, 0.0);
    EXPECT_EQ(coverage[2].samples, 0);

    const std::vector<host::HiddenJoint> hidden = host::hiddenJoints(scene.skeleton, scene.shape, coverage);
    ASSERT_EQ(hidden.size(), 2u);
    EXPECT_EQ(hidden[0].joint, 1);
    EXPECT_EQ(hidden[0].why, "self");
    EXPECT_EQ(hidden[0].visible, 0.0);
    EXPECT_EQ(hidden[1].joint, 2);
    EXPECT_EQ(hidden[1].why, "out-of-frame");

    // Moved up out of the way, the rear capsule is seen.
    Pose pose = Pose::rest(scene.skeleton);
    pose.translation[1] = Eigen::Vector3d(0, 100, 0);
    renderer.render(pose, 0, luma, nullptr, nullptr, &coverage);
    EXPECT_EQ(coverage[1].visibleSamples, coverage[1].samples);
    EXPECT_EQ(host::hiddenJoints(scene.skeleton, scene.shape, coverage).size(), 1u);
}

TEST(Occlusion, WriterProducesTheDocumentedJson)
{
    Scene scene;
    const std::string path = test::makeTempDir("occlusion") + "/occlusion.json";
    host::OcclusionWriter writer(path, host::OcclusionThresholds());
    writer.writeFrame(scene.skeleton, {});
    writer.writeFrame(scene.skeleton, {{1, "self", 0.125}, {2, "out-of-frame", 0.0}});
    writer.close();
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(text.str(),
              "{\n"
              "  \"thresholds\": {\"in_frame\": 0.5, \"visible\": 0.25},\n"
              "  \"frames\": [\n"
              "    {\"frame\": 0, \"hidden\": []},\n"
              "    {\"frame\": 1, \"hidden\": [{\"joint\": \"Behind\", \"why\": \"self\", \"visible\": 0.125}, "
              "{\"joint\": \"Away\", \"why\": \"out-of-frame\", \"visible\": 0.000}]}\n"
              "  ]\n"
              "}\n");
    EXPECT_THROW(writer.writeFrame(scene.skeleton, {}), std::runtime_error);
}

namespace {

// Hips with two vertical legs 200 mm apart, 1 m in front of the camera.
struct LegScene {
    Skeleton skeleton;
    BodyShape shape;
    Camera camera;

    LegScene()
    {
        EXPECT_TRUE(skeleton.addJoint(joint("Hips", -1)).isOk());
        EXPECT_TRUE(skeleton.addJoint(joint("LeftLeg", 0)).isOk());
        EXPECT_TRUE(skeleton.addJoint(joint("LeftFoot", 1)).isOk());
        EXPECT_TRUE(skeleton.addJoint(joint("RightLeg", 0)).isOk());
        shape.mmPerUnit = 1;
        shape.capsules[shape.count++] = capsule(0, {-120, 60, -1000}, {120, 60, -1000}, 50);
        shape.capsules[shape.count++] = capsule(1, {-100, -60, -1000}, {-100, -300, -1000}, 40);
        shape.capsules[shape.count++] = capsule(2, {-100, -320, -1000}, {-100, -420, -1000}, 30);
        shape.capsules[shape.count++] = capsule(3, {100, 0, -1000}, {100, -420, -1000}, 40);
        camera.width = 320;
        camera.height = 240;
        camera.fx = camera.fy = 120;
        camera.cx = 160;
        camera.cy = 120;
        camera.R = Eigen::Vector3d(1, -1, -1).asDiagonal();
    }
};

host::Occluder panel(const Eigen::Vector3d &centre, const Eigen::Vector3d &halfSize)
{
    host::Occluder o;
    o.halfSize = halfSize;
    o.path = {{0.0, centre}};
    return o;
}

std::vector<host::HiddenJoint> hiddenWith(const LegScene &scene, const std::vector<host::Occluder> &occluders)
{
    host::RenderOptions options;
    options.noiseSigma = 0;
    options.floor = false;
    const host::Renderer renderer(scene.skeleton, scene.shape, scene.camera, options, occluders);
    std::vector<std::uint8_t> luma;
    std::vector<host::CapsuleCoverage> coverage;
    renderer.render(Pose::rest(scene.skeleton), 0, luma, nullptr, nullptr, &coverage);
    return host::hiddenJoints(scene.skeleton, scene.shape, coverage);
}

}  // namespace

TEST(Occlusion, AnOccluderOverOneLegHidesExactlyItsJoints)
{
    const LegScene scene;
    EXPECT_TRUE(hiddenWith(scene, {}).empty());

    // A panel 200 mm nearer the camera over the left leg: x ∈ [−160, −40]
    // and y up to −8 at its depth cover x ∈ [−200, −50] and y up to −10
    // at the leg's, from below the foot to just under the hips.
    const std::vector<host::HiddenJoint> hidden = hiddenWith(scene, {panel({-100, -300, -800}, {60, 292, 10})});
    ASSERT_EQ(hidden.size(), 2u);
    EXPECT_EQ(scene.skeleton.joint(hidden[0].joint).name, std::string("LeftLeg"));
    EXPECT_EQ(hidden[0].why, "occluder");
    EXPECT_EQ(hidden[0].visible, 0.0);
    EXPECT_EQ(scene.skeleton.joint(hidden[1].joint).name, std::string("LeftFoot"));
    EXPECT_EQ(hidden[1].why, "occluder");

    // The same panel behind the legs hides nothing.
    EXPECT_TRUE(hiddenWith(scene, {panel({-100, -300, -1200}, {60, 292, 10})}).empty());
}

TEST(Occlusion, BodyInFrontOfTheOccluderStaysSelf)
{
    // The right leg moved behind the hips' capsule, and a panel behind both:
    // the leg is hidden by the body, not by the panel.
    LegScene scene;
    scene.shape.capsules[3] = capsule(3, {-100, 60, -1200}, {100, 60, -1200}, 20);
    const std::vector<host::HiddenJoint> hidden = hiddenWith(scene, {panel({0, 60, -1400}, {300, 100, 10})});
    ASSERT_EQ(hidden.size(), 1u);
    EXPECT_EQ(scene.skeleton.joint(hidden[0].joint).name, std::string("RightLeg"));
    EXPECT_EQ(hidden[0].why, "self");
}

TEST(Occlusion, ReadsBackWhatTheWriterWrote)
{
    Scene scene;
    const std::string path = test::makeTempDir("occlusion-read") + "/occlusion.json";
    host::OcclusionWriter writer(path, {0.4, 0.3});
    writer.writeFrame(scene.skeleton, {});
    writer.writeFrame(scene.skeleton, {{1, "occluder", 0.125}, {2, "out-of-frame", 0.0}});
    writer.writeFrame(scene.skeleton, {{0, "self", 0.2}});
    writer.close();
    const host::OcclusionTruth truth = host::loadOcclusion(path, scene.skeleton);
    EXPECT_EQ(truth.thresholds.inFrame, 0.4);
    EXPECT_EQ(truth.thresholds.visible, 0.3);
    ASSERT_EQ(truth.frames.size(), 3u);
    EXPECT_TRUE(truth.frames[0].empty());
    ASSERT_EQ(truth.frames[1].size(), 2u);
    EXPECT_EQ(truth.frames[1][0].joint, 1);
    EXPECT_EQ(truth.frames[1][0].why, "occluder");
    EXPECT_EQ(truth.frames[1][0].visible, 0.125);
    EXPECT_EQ(truth.frames[1][1].why, "out-of-frame");
    EXPECT_TRUE(truth.isHidden(2, 0));
    EXPECT_FALSE(truth.isHidden(2, 1));
    EXPECT_FALSE(truth.isHidden(3, 0));
}

TEST(Occlusion, ReadingNamesTheLineAndColumnOfABadEntry)
{
    Scene scene;
    const std::string dir = test::makeTempDir("occlusion-bad");
    auto messageFor = [&](const std::string &name, const std::string &text) {
        const std::string path = test::writeFile(dir + "/" + name, text);
        try {
            host::loadOcclusion(path, scene.skeleton);
        } catch (const std::exception &e) {
            return std::string(e.what()).substr(path.size());
        }
        return std::string("(no exception)");
    };
    const std::string head = "{\n  \"thresholds\": {\"in_frame\": 0.5, \"visible\": 0.25},\n  \"frames\": [\n";
    EXPECT_EQ(messageFor("joint.json", head + "    {\"frame\": 0, \"hidden\": []},\n"
                                              "    {\"frame\": 1, \"hidden\": [{\"joint\": \"Tail\", \"why\": \"self\"}]}\n  ]\n}\n"),
              ":5:39: 'hidden[0].joint' names no joint of the skeleton");
    EXPECT_EQ(messageFor("why.json", head + "    {\"frame\": 0, \"hidden\": [{\"joint\": \"Away\", \"why\": \"fog\"}]}\n  ]\n}\n"),
              ":4:54: 'hidden[0].why' must be self, occluder or out-of-frame");
    EXPECT_EQ(messageFor("order.json", head + "    {\"frame\": 1, \"hidden\": []}\n  ]\n}\n"),
              ":4:15: 'frame' is 1, expected 0 (frames in order from 0)");
    EXPECT_EQ(messageFor("open.json", head + "    {\"frame\": 0, \"hidden\": []}\n"), ":1:1: this bracket is never closed");
}
