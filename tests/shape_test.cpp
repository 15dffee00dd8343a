#include "eigentrack/shape.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "eigentrack/bvh.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

const char *const kBandai = "bandai/dataset-1_walk_normal_001.bvh";
const char *const kCmu = "cmu/131_01.bvh";

Skeleton loadSkeleton(const char *relative)
{
    auto reader = std::make_unique<BvhReader>();
    const Status s = reader->open(test::dataPath(relative).c_str());
    EXPECT_TRUE(s.isOk()) << s.message();
    return reader->skeleton();
}

const Skeleton &bandai()
{
    static const Skeleton skeleton = loadSkeleton(kBandai);
    return skeleton;
}

const Skeleton &cmu()
{
    static const Skeleton skeleton = loadSkeleton(kCmu);
    return skeleton;
}

std::string writeShape(const std::string &text)
{
    static const std::string dir = test::makeTempDir("shape");
    return test::writeFile(dir + "/shape.json", text);
}

// The error loading `text` gives, with the temporary path replaced by "shape.json".
std::string loadError(const std::string &text, const Skeleton &skeleton = bandai())
{
    const std::string path = writeShape(text);
    Expected<BodyShape> shape = loadShape(path.c_str(), skeleton);
    if (shape.isOk()) return "<ok>";
    std::string message = shape.status().message();
    if (message.compare(0, path.size(), path) == 0) message = "shape.json" + message.substr(path.size());
    return message;
}

double distanceToSegment(const Eigen::Vector3d &p, const Eigen::Vector3d &a, const Eigen::Vector3d &b)
{
    const Eigen::Vector3d ab = b - a;
    const double s = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    return (a + s * ab - p).norm();
}

bool covers(const BodyShape &shape, int joint, const Eigen::Vector3d &point)
{
    for (int i = 0; i < shape.count; ++i) {
        const Capsule &c = shape.capsules[i];
        if (c.joint == joint && distanceToSegment(point, c.a, c.b) <= c.radius) return true;
    }
    return false;
}

void expectSameShape(const BodyShape &a, const BodyShape &b)
{
    ASSERT_EQ(a.count, b.count);
    EXPECT_EQ(a.mmPerUnit, b.mmPerUnit);
    for (int i = 0; i < a.count; ++i) {
        EXPECT_EQ(a.capsules[i].joint, b.capsules[i].joint) << i;
        EXPECT_EQ(a.capsules[i].a, b.capsules[i].a) << i;
        EXPECT_EQ(a.capsules[i].b, b.capsules[i].b) << i;
        EXPECT_EQ(a.capsules[i].radius, b.capsules[i].radius) << i;
    }
}

}  // namespace

TEST(Shape, LoadsTheInterfacesExampleAgainstBandai)
{
    const std::string path = writeShape(R"({
  "units": "cm",
  "segments": [
    {"joint": "UpperLeg_L", "to": "LowerLeg_L", "radius": 7.5},
    {"joint": "Hand_L", "to": [0, 0, 0], "length": 10.0, "radius": 4.0},
    {"joint": "Chest", "to": "Neck", "radius": 14.0}
  ]
})");
    const Skeleton &skeleton = bandai();
    Expected<BodyShape> shape = loadShape(path.c_str(), skeleton);
    ASSERT_TRUE(shape.isOk()) << shape.status().message();
    EXPECT_EQ(shape->mmPerUnit, 10.0);
    ASSERT_EQ(shape->count, 3);

    const Capsule &thigh = shape->capsules[0];
    EXPECT_EQ(thigh.joint, skeleton.find("UpperLeg_L"));
    EXPECT_EQ(thigh.a, Eigen::Vector3d::Zero());
    EXPECT_EQ(thigh.b, skeleton.joint(skeleton.find("LowerLeg_L")).offset);
    EXPECT_EQ(thigh.b, Eigen::Vector3d(39.0811, 0, -1.23785e-05));
    EXPECT_EQ(thigh.radius, 7.5);

    // A zero direction with a length continues the hand's own bone (its
    // OFFSET from the forearm points along +x).
    const Capsule &hand = shape->capsules[1];
    EXPECT_EQ(hand.joint, skeleton.find("Hand_L"));
    EXPECT_EQ(hand.a, Eigen::Vector3d::Zero());
    EXPECT_NEAR((hand.b - Eigen::Vector3d(10, 0, 0)).norm(), 0, 1e-12);
    EXPECT_EQ(hand.radius, 4.0);

    const Capsule &chest = shape->capsules[2];
    EXPECT_EQ(chest.joint, skeleton.find("Chest"));
    EXPECT_EQ(chest.b, Eigen::Vector3d(16.3773, 0, 0));
    EXPECT_EQ(chest.radius, 14.0);
}

TEST(Shape, PointsDirectionsStartPointsAndEndSites)
{
    const std::string path = writeShape(R"({"units": "in", "segments": [
        {"joint": "Hips", "to": [1, 2, 3], "radius": 1},
        {"joint": "Hips", "from": [1, 0, 0], "to": [0, 3, 4], "length": 10, "radius": 2},
        {"joint": "Neck", "to": "Head", "length": 2, "radius": 3},
        {"joint": "Head", "to": "End Site", "radius": 4, "comment": "ignored"}
    ]})");
    const Skeleton &skeleton = bandai();
    Expected<BodyShape> shape = loadShape(path.c_str(), skeleton);
    ASSERT_TRUE(shape.isOk()) << shape.status().message();
    EXPECT_EQ(shape->mmPerUnit, 25.4);
    EXPECT_EQ(shape->capsules[0].b, Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(shape->capsules[1].a, Eigen::Vector3d(1, 0, 0));
    EXPECT_NEAR((shape->capsules[1].b - Eigen::Vector3d(1, 6, 8)).norm(), 0, 1e-12);
    EXPECT_NEAR((shape->capsules[2].b - Eigen::Vector3d(2, 0, 0)).norm(), 0, 1e-12);  // Head's OFFSET is +x
    EXPECT_EQ(shape->capsules[3].b, Eigen::Vector3d::Zero());  // Bandai's head End Site is (0, 0, 0)
}

TEST(Shape, UnitsAndExplicitScale)
{
    auto scale = [](const std::string &members) {
        const std::string path =
            writeShape("{" + members + "\"segments\": [{\"joint\": \"Hips\", \"to\": [0, 1, 0], \"radius\": 1}]}");
        Expected<BodyShape> shape = loadShape(path.c_str(), bandai());
        EXPECT_TRUE(shape.isOk()) << shape.status().message();
        return shape->mmPerUnit;
    };
    EXPECT_EQ(scale("\"units\": \"mm\", "), 1.0);
    EXPECT_EQ(scale("\"units\": \"cm\", "), 10.0);
    EXPECT_EQ(scale("\"units\": \"m\", "), 1000.0);
    EXPECT_EQ(scale("\"units\": \"in\", "), 25.4);
    EXPECT_EQ(scale("\"units\": \"in\", \"mm_per_unit\": 56.444, "), 56.444);  // the explicit number wins
    EXPECT_EQ(scale("\"mm_per_unit\": 3, "), 3.0);
    EXPECT_EQ(scale(""), estimateMmPerUnit(bandai()));
}

TEST(Shape, EstimatesMillimetresPerUnit)
{
    // Bandai is in centimetres; its rest pose is not upright (every bone
    // along x), so only the straightened chain measures it.
    const double bandaiMm = estimateMmPerUnit(bandai());
    EXPECT_NEAR(bandaiMm, 10.0, 1.5);
    // CMU: ASF length 0.45 inch = 56.444 mm per unit. Its skeleton is 1.37 m
    // tall at that scale, so the 1.70 m assumption overestimates the unit.
    const double cmuMm = estimateMmPerUnit(cmu());
    EXPECT_NEAR(cmuMm, 56.444, 0.2 * 56.444);
    std::printf("estimated mm per unit: CMU %.4f (true 56.444), Bandai %.4f (true 10)\n", cmuMm, bandaiMm);

    // An upright hand-made skeleton without head or foot names: the rest
    // pose's vertical extent, 1.70 m in millimetres, is one unit per mm.
    Skeleton skeleton;
    Joint root;
    std::strcpy(root.name, "Root");
    ASSERT_TRUE(skeleton.addJoint(root).isOk());
    Joint top;
    std::strcpy(top.name, "Top");
    top.parent = 0;
    top.offset = Eigen::Vector3d(0, 700, 0);
    top.hasEndSite = true;
    top.endSite = Eigen::Vector3d(0, 100, 0);
    ASSERT_TRUE(skeleton.addJoint(top).isOk());
    Joint bottom;
    std::strcpy(bottom.name, "Bottom");
    bottom.parent = 0;
    bottom.offset = Eigen::Vector3d(30, -900, 0);
    ASSERT_TRUE(skeleton.addJoint(bottom).isOk());
    EXPECT_DOUBLE_EQ(estimateBodyHeight(skeleton), 1700.0);
    EXPECT_DOUBLE_EQ(estimateMmPerUnit(skeleton), 1.0);
    EXPECT_EQ(estimateMmPerUnit(Skeleton()), 10.0);  // nothing to measure
}

TEST(Shape, DefaultShapesCoverBothBundledSkeletons)
{
    for (const Skeleton *skeleton : {&bandai(), &cmu()}) {
        BodyShape shape;
        ASSERT_TRUE(defaultShape(*skeleton, shape).isOk());
        const BodyShape byValue = defaultShape(*skeleton);
        expectSameShape(shape, byValue);
        const double height = estimateBodyHeight(*skeleton);
        EXPECT_EQ(shape.mmPerUnit, estimateMmPerUnit(*skeleton));
        ASSERT_GT(shape.count, 15);
        ASSERT_LE(shape.count, kMaxCapsules);

        double thickestLimb = 0, thinnestTorso = 1e9;
        for (int i = 0; i < shape.count; ++i) {
            const Capsule &c = shape.capsules[i];
            ASSERT_GE(c.joint, 0);
            ASSERT_LT(c.joint, skeleton->jointCount());
            EXPECT_GE(c.radius, 0.02 * height - 1e-12) << skeleton->joint(c.joint).name;
            EXPECT_GT((c.b - c.a).norm(), 1e-3 * height) << skeleton->joint(c.joint).name;
            const char *name = skeleton->joint(c.joint).name;
            if (std::strstr(name, "Arm") || std::strstr(name, "Elbow") || std::strstr(name, "Knee") ||
                std::strstr(name, "LowerLeg"))
                thickestLimb = std::max(thickestLimb, c.radius);
            if (std::strcmp(name, "Chest") == 0 || std::strcmp(name, "Spine") == 0 ||
                std::strcmp(name, "lowerback") == 0)
                thinnestTorso = std::min(thinnestTorso, c.radius);
        }
        EXPECT_GT(thinnestTorso, thickestLimb);

        // Every bone of non-zero length is inside a capsule of its joint
        // (except the bone from Bandai's extra root to the hips, which is not
        // rigid), and every leaf (head, hands, feet) carries a capsule that
        // reaches beyond its origin.
        for (int j = 1; j < skeleton->jointCount(); ++j) {
            const Joint &joint = skeleton->joint(j);
            const Joint &parent = skeleton->joint(joint.parent);
            if (parent.parent < 0 && std::strcmp(parent.name, "joint_Root") == 0) continue;
            if (joint.offset.norm() > 1e-3 * height) {
                EXPECT_TRUE(covers(shape, joint.parent, joint.offset)) << parent.name << " -> " << joint.name;
                EXPECT_TRUE(covers(shape, joint.parent, 0.5 * joint.offset)) << parent.name << " -> " << joint.name;
            }
            if (skeleton->childCount(j) == 0) {
                bool found = false;
                for (int i = 0; i < shape.count; ++i)
                    if (shape.capsules[i].joint == j && shape.capsules[i].b.norm() > 0.01 * height) found = true;
                EXPECT_TRUE(found) << joint.name;
            }
        }
    }
    // Bandai's joint_Root → Hips (the hips' height above the floor) is no bone.
    const BodyShape shape = defaultShape(bandai());
    for (int i = 0; i < shape.count; ++i) EXPECT_NE(shape.capsules[i].joint, bandai().find("joint_Root"));
}

TEST(Shape, DefaultShapeOverflowNamesKMaxCapsules)
{
    // A root with kMaxCapsules + 1 rigid bones.
    Skeleton skeleton;
    Joint root;
    std::strcpy(root.name, "Root");
    root.hasEndSite = false;
    ASSERT_TRUE(skeleton.addJoint(root).isOk());
    for (int i = 0; i <= kMaxCapsules; ++i) {
        Joint leaf;
        std::snprintf(leaf.name, sizeof(leaf.name), "Leaf%d", i);
        leaf.parent = 0;
        leaf.offset = Eigen::Vector3d(std::cos(i), 1 + 0.01 * i, std::sin(i));
        leaf.hasEndSite = true;
        leaf.endSite = Eigen::Vector3d(0, 0.5, 0);
        ASSERT_TRUE(skeleton.addJoint(leaf).isOk());
    }
    BodyShape shape;
    const Status s = defaultShape(skeleton, shape);
    EXPECT_EQ(s.code(), -ERANGE);
    EXPECT_NE(std::string(s.message()).find("more than kMaxCapsules = 48"), std::string::npos) << s.message();
    const BodyShape kept = defaultShape(skeleton);
    EXPECT_EQ(kept.count, kMaxCapsules);
    for (int i = 0; i < kept.count; ++i) EXPECT_GT(kept.capsules[i].radius, 0);
}

TEST(Shape, SaveLoadRoundTripIsExact)
{
    const std::string path = writeShape("");
    for (const Skeleton *skeleton : {&bandai(), &cmu()}) {
        BodyShape shape = defaultShape(*skeleton);
        shape.capsules[0].a = Eigen::Vector3d(0.1, -1.0 / 3.0, 2e-9);  // exercise "from"
        ASSERT_TRUE(saveShape(path.c_str(), *skeleton, shape).isOk());
        Expected<BodyShape> back = loadShape(path.c_str(), *skeleton);
        ASSERT_TRUE(back.isOk()) << back.status().message();
        expectSameShape(shape, *back);
    }
    BodyShape named;
    named.count = 1;
    named.mmPerUnit = 10.0;
    named.capsules[0].joint = bandai().find("Head");
    named.capsules[0].b = Eigen::Vector3d(0, 20, 0);
    named.capsules[0].radius = 9;
    ASSERT_TRUE(saveShape(path.c_str(), bandai(), named).isOk());
    Expected<BodyShape> back = loadShape(path.c_str(), bandai());
    ASSERT_TRUE(back.isOk()) << back.status().message();
    expectSameShape(named, *back);

    named.capsules[0].joint = 99;
    EXPECT_FALSE(saveShape(path.c_str(), bandai(), named).isOk());
}

TEST(Shape, ErrorsNameFileLineAndJoint)
{
    EXPECT_EQ(loadError(R"({
  "units": "cm",
  "segments": [
    {"joint": "Elbow_L", "to": "LowerArm_L", "radius": 4}
  ]
})"),
              "shape.json:4:15: 'segments[0].joint' is 'Elbow_L', which is no joint of the skeleton");
    EXPECT_EQ(loadError(R"({"segments": [
  {"joint": "UpperArm_L", "to": "Hand_L", "radius": 4}]})"),
              "shape.json:2:33: 'segments[0].to' is 'Hand_L', which is not a child of 'UpperArm_L'");
    EXPECT_EQ(loadError(R"({"segments": [
  {"joint": "UpperArm_L", "to": "Wrist", "radius": 4}]})"),
              "shape.json:2:33: 'segments[0].to' is 'Wrist', which is no joint of the skeleton");
    EXPECT_EQ(loadError(R"({"segments": [
  {"joint": "Hips", "to": [0, 1, 0], "radius": 4},
  {"joint": "Hips", "to": [0, 1, 0], "radius": 4},
  {"joint": "Hips", "to": [0, 1, 0], "radius": -4}]})"),
              "shape.json:4:48: 'segments[2].radius' must be positive");
    EXPECT_EQ(loadError(R"({"segments": [{"joint": "Hips", "to": [0, 1], "radius": 4}]})"),
              "shape.json:1:39: 'segments[0].to' must be an array of 3 numbers");
    EXPECT_EQ(loadError(R"({"segments": [{"joint": "Hips", "to": 5, "radius": 4}]})"),
              "shape.json:1:39: 'segments[0].to' must be a child joint's name or an [x, y, z] point");
    EXPECT_EQ(loadError(R"({"segments": [{"joint": "Hips", "to": [0, 1, 0]}]})"),
              "shape.json:1:15: missing 'segments[0].radius'");
    EXPECT_EQ(loadError(R"({"segments": [{"joint": 3, "to": [0, 1, 0], "radius": 1}]})"),
              "shape.json:1:25: 'segments[0].joint' must be a string (a joint name)");
    EXPECT_EQ(loadError(R"({"segments": [{"joint": "Hips", "to": [1, 0, 0], "length": 0, "radius": 1}]})"),
              "shape.json:1:60: 'segments[0].length' must be positive");
    EXPECT_EQ(loadError(R"({"segments": [{"joint": "joint_Root", "to": [0, 0, 0], "length": 2, "radius": 1}]})"),
              "shape.json:1:45: 'segments[0].to' is a zero direction and 'joint_Root' has a zero OFFSET to continue");
    EXPECT_EQ(loadError(R"({"segments": [{"joint": "Chest", "to": "End Site", "radius": 1}]})"),
              "shape.json:1:40: 'segments[0].to' is 'End Site', but 'Chest' has none");
    EXPECT_EQ(loadError(R"({"units": "feet", "segments": []})"),
              "shape.json:1:11: 'units' must be one of \"mm\", \"cm\", \"m\", \"in\"");
    EXPECT_EQ(loadError(R"({"mm_per_unit": -1, "segments": []})"), "shape.json:1:17: 'mm_per_unit' must be positive");
    EXPECT_EQ(loadError(R"({"segments": []})"), "shape.json:1:14: 'segments' must hold at least one segment");
    EXPECT_EQ(loadError(R"({"segments": {}})"), "shape.json:1:14: 'segments' must be an array of segments");
    EXPECT_EQ(loadError(R"({"units": "cm"})"), "shape.json:1:1: missing 'segments'");
    EXPECT_EQ(loadError("{\"segments\": [{\"joint\": \"" + std::string(kMaxJointNameLength, 'J') +
                        "\", \"to\": [0, 1, 0], \"radius\": 1}]}"),
              "shape.json:1:25: 'segments[0].joint' is no joint of the skeleton (longer than kMaxJointNameLength - "
              "1 = 47 bytes)");

    std::string many = "{\"segments\": [";
    for (int i = 0; i <= kMaxCapsules; ++i)
        many += std::string(i ? "," : "") + "\n {\"joint\": \"Hips\", \"to\": [0, 1, 0], \"radius\": 1}";
    EXPECT_EQ(loadError(many + "]}"), "shape.json:1:14: 'segments' has 49 segments, more than kMaxCapsules = 48");
    EXPECT_EQ(loadError("{\"segments\": [\n  {\"joint\": \"Hips\" \"to\": [0, 1, 0]}]}"),
              "shape.json:2:20: expected ',' or '}' in object, found '\"'");
}
