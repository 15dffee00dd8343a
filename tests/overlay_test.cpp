#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "eigentrack/host/occlusion.hpp"
#include "eigentrack/host/overlay.hpp"
#include "skeleton_builder.hpp"
#include "test_data.hpp"

using namespace eigentrack;
using eigentrack::test::joint;

namespace {

constexpr Rgb8 kBlack{0, 0, 0};

bool operator==(Rgb8 a, Rgb8 b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

// Root (no capsule) with two children, each with one capsule.
struct Scene {
    Skeleton skeleton;
    BodyShape shape;
    Camera camera;

    Scene()
    {
        EXPECT_TRUE(skeleton.addJoint(joint("Root", -1)).isOk());
        EXPECT_TRUE(skeleton.addJoint(joint("Arm", 0)).isOk());
        EXPECT_TRUE(skeleton.addJoint(joint("Leg", 0)).isOk());
        shape.mmPerUnit = 1;
        Capsule arm;
        arm.joint = 1;
        arm.a = {-100, 0, -1000};
        arm.b = {100, 0, -1000};
        arm.radius = 50;
        shape.capsules[shape.count++] = arm;
        Capsule leg = arm;
        leg.joint = 2;
        leg.a = {0, -200, -1000};
        leg.b = {0, -300, -1000};
        shape.capsules[shape.count++] = leg;
        camera.width = 160;
        camera.height = 120;
        camera.fx = camera.fy = 200;
        camera.cx = 80;
        camera.cy = 60;
        camera.R = Eigen::Vector3d(1, -1, -1).asDiagonal();
    }
};

int countColour(const host::RgbImage &image, Rgb8 colour)
{
    int n = 0;
    for (const Rgb8 &p : image.pixels) n += p == colour;
    return n;
}

}  // namespace

TEST(Overlay, CapsuleOutlineLiesOnItsProjectedSilhouette)
{
    const Scene scene;
    host::RgbImage image(160, 120);
    host::OverlayStyle style;
    host::drawBody(image, scene.camera, scene.skeleton, scene.shape, Pose::rest(scene.skeleton),
                   {host::SegmentState::Unknown, host::SegmentState::Observed, host::SegmentState::Completed}, style);
    // The arm: axis u ∈ [60, 100] on v = 60, radius 10 px; its side lines
    // are at v = 50 and 70, its caps reach u = 50 and 110.
    EXPECT_TRUE(image.at(80, 50) == style.observed);
    EXPECT_TRUE(image.at(80, 70) == style.observed);
    EXPECT_TRUE(image.at(80, 60) == style.observed);  // the axis
    EXPECT_TRUE(image.at(50, 60) == style.observed);
    EXPECT_TRUE(image.at(110, 60) == style.observed);
    EXPECT_TRUE(image.at(80, 55) == kBlack);          // inside, between axis and side
    EXPECT_TRUE(image.at(80, 45) == kBlack);
    // The leg, completed: axis v ∈ [100, 120) at u = 80, sides at u = 70, 90.
    EXPECT_TRUE(image.at(70, 110) == style.completed);
    EXPECT_TRUE(image.at(90, 110) == style.completed);
    EXPECT_EQ(countColour(image, style.unknown), 0);
    // Without states everything is drawn as unknown.
    host::RgbImage plain(160, 120);
    host::drawBody(plain, scene.camera, scene.skeleton, scene.shape, Pose::rest(scene.skeleton), {}, style);
    EXPECT_TRUE(plain.at(80, 50) == style.unknown);
    EXPECT_EQ(countColour(plain, style.observed), 0);
}

TEST(Overlay, LinesAndTextStayInsideTheImage)
{
    host::RgbImage image(20, 10);
    host::drawLine(image, {-1e9, 5}, {1e9, 5}, {255, 0, 0});  // far-off ends: clipped, still drawn
    EXPECT_EQ(countColour(image, {255, 0, 0}), 20);
    host::drawLine(image, {2, 2}, {2, 2}, {0, 255, 0}, 3);
    EXPECT_EQ(countColour(image, {0, 255, 0}), 9);
    host::RgbImage text(12, 5);
    host::drawText(text, 0, 0, "10", {255, 255, 255});
    // "1" has 8 inked cells and "0" 12.
    EXPECT_EQ(countColour(text, {255, 255, 255}), 20);
    host::drawText(text, 100, 100, "123", {1, 2, 3}, 3);  // off the image: nothing
    EXPECT_EQ(countColour(text, {1, 2, 3}), 0);
}

TEST(Overlay, TrackLogGivesEachFrameItsStates)
{
    const Scene scene;
    const std::string dir = test::makeTempDir("overlay-log");
    const std::string path = test::writeFile(
        dir + "/track.jsonl",
        "{\"frame\":0,\"features\":10}\n"
        "{\"frame\":1,\"observed\":[\"Arm\",\"Leg\"],\"completed\":[]}\n"
        "\n"
        "{\"frame\":3,\"observed\":[\"Arm\"],\"completed\":[\"Leg\"]}\n");
    const std::vector<host::LoggedFrame> log = host::loadTrackLog(path, scene.skeleton);
    ASSERT_EQ(log.size(), 4u);
    EXPECT_FALSE(log[0].hasStates);
    ASSERT_TRUE(log[1].hasStates);
    EXPECT_EQ(log[1].states[0], host::SegmentState::Unknown);
    EXPECT_EQ(log[1].states[2], host::SegmentState::Observed);
    EXPECT_FALSE(log[2].hasStates);
    EXPECT_EQ(log[3].states[1], host::SegmentState::Observed);
    EXPECT_EQ(log[3].states[2], host::SegmentState::Completed);

    auto messageFor = [&](const std::string &text) {
        const std::string bad = test::writeFile(dir + "/bad.jsonl", text);
        try {
            host::loadTrackLog(bad, scene.skeleton);
        } catch (const std::exception &e) {
            return std::string(e.what()).substr(bad.size());
        }
        return std::string("(no exception)");
    };
    EXPECT_EQ(messageFor("{\"frame\":0}\n{\"frame\":1,\"completed\":[\"Tail\"]}\n"),
              ":2:1:25: 'completed[0]' names no joint of the skeleton");
    EXPECT_EQ(messageFor("{\"frame\":0,\"observed\":\"Arm\"}\n"), ":1:1:23: 'observed' must be an array of joint names");
    EXPECT_EQ(messageFor("{\"observed\":[]}\n"), ":1:1:1: missing 'frame'");
}

TEST(Overlay, ContactSheetTilesAndLabels)
{
    std::vector<host::RgbImage> tiles = {host::RgbImage(30, 20, {200, 0, 0}), host::RgbImage(30, 20, {0, 200, 0}),
                                         host::RgbImage(30, 20, {0, 0, 200})};
    const host::RgbImage sheet = host::contactSheet(tiles, {"1", "22", "3"}, 2);
    EXPECT_EQ(sheet.width, 2 * 30 + 3 * 4);
    EXPECT_EQ(sheet.height, 2 * 20 + 3 * 4);
    EXPECT_TRUE(sheet.at(4 + 29, 4 + 19) == (Rgb8{200, 0, 0}));
    EXPECT_TRUE(sheet.at(4 + 34 + 29, 4 + 19) == (Rgb8{0, 200, 0}));
    EXPECT_TRUE(sheet.at(4 + 29, 4 + 24 + 19) == (Rgb8{0, 0, 200}));
    EXPECT_TRUE(sheet.at(4 + 34 + 5, 4 + 24 + 5) == (Rgb8{24, 24, 24}));  // the empty fourth place
    EXPECT_GT(countColour(sheet, {255, 255, 255}), 0);                     // the labels
    tiles.push_back(host::RgbImage(31, 20));
    EXPECT_THROW(host::contactSheet(tiles, {}, 2), std::runtime_error);
}

TEST(Overlay, AngleSeriesIsUnwrappedAndWindowsMerged)
{
    host::Motion motion;
    Joint root = joint("Root", -1);
    root.channelCount = 3;
    root.channels[0] = Channel::Zrotation;
    root.channels[1] = Channel::Xrotation;
    root.channels[2] = Channel::Yrotation;
    ASSERT_TRUE(motion.skeleton.addJoint(root).isOk());
    motion.frames = {{0, 170, 0}, {0, -175, 0}, {0, 178, 0}, {0, -90, 5}};
    const std::vector<double> x = host::rotationChannelSeries(motion, 0, 0);
    ASSERT_EQ(x.size(), 4u);
    EXPECT_EQ(x[1], 185.0);
    EXPECT_EQ(x[2], 178.0);
    EXPECT_EQ(x[3], 270.0);
    EXPECT_EQ(host::rotationChannelSeries(motion, 0, 1)[3], 5.0);

    host::OcclusionTruth truth;
    truth.frames.resize(8);
    for (int f : {2, 3, 4, 6}) truth.frames[f].push_back({0, "occluder", 0.0});
    const std::vector<host::ShadedInterval> windows = host::hiddenIntervals(truth, 0, 10);
    ASSERT_EQ(windows.size(), 2u);
    EXPECT_DOUBLE_EQ(windows[0].begin, 0.15);
    EXPECT_DOUBLE_EQ(windows[0].end, 0.45);
    EXPECT_DOUBLE_EQ(windows[1].begin, 0.55);
    EXPECT_DOUBLE_EQ(windows[1].end, 0.65);
    EXPECT_TRUE(host::hiddenIntervals(truth, 1, 10).empty());
}
