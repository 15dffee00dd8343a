#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "eigentrack/host/occlusion.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

Joint joint(const char *name, int parent)
{
    Joint j;
    std::strcpy(j.name, name);
    j.parent = parent;
    return j;
}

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
