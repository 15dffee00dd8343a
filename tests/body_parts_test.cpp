#include "eigentrack/host/body_parts.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "eigentrack/host/motion.hpp"
#include "test_data.hpp"

namespace eigentrack {
namespace {

using host::BodyPart;
using host::BodySide;

const Skeleton &cmu()
{
    static const host::Motion motion = host::loadMotion(test::dataPath("cmu/131_01.bvh"));
    return motion.skeleton;
}

const Skeleton &bandai()
{
    static const host::Motion motion = host::loadMotion(test::dataPath("bandai/dataset-1_walk_normal_001.bvh"));
    return motion.skeleton;
}

std::vector<std::string> names(const Skeleton &skeleton, const std::vector<int> &joints)
{
    std::vector<std::string> out;
    for (int j : joints) out.push_back(skeleton.joint(j).name);
    return out;
}

std::vector<std::string> partNames(const Skeleton &skeleton, BodyPart part)
{
    return names(skeleton, host::bodyPartJoints(skeleton, part));
}

BodySide side(const Skeleton &skeleton, const char *name)
{
    const int j = skeleton.find(name);
    EXPECT_GE(j, 0) << name;
    return host::jointSide(skeleton, j);
}

std::string counterpart(const Skeleton &skeleton, const char *name)
{
    const int k = host::counterpartJoint(skeleton, skeleton.find(name));
    return k < 0 ? std::string("-") : std::string(skeleton.joint(k).name);
}

// A skeleton from BVH text (one frame of zeros).
Skeleton skeletonFrom(const std::string &hierarchy, const std::string &tag)
{
    const std::string dir = test::makeTempDir(tag);
    int channels = 0;
    for (std::size_t at = hierarchy.find("CHANNELS"); at != std::string::npos; at = hierarchy.find("CHANNELS", at + 1))
        channels += std::stoi(hierarchy.substr(at + 9));
    std::string frame;
    for (int c = 0; c < channels; ++c) frame += c ? " 0" : "0";
    const std::string path =
        test::writeFile(dir + "/s.bvh", "HIERARCHY\n" + hierarchy + "MOTION\nFrames: 1\nFrame Time: 0.0333333\n" + frame + "\n");
    return host::loadMotion(path).skeleton;
}

TEST(BodyParts, SidesAndCounterpartsOfTheCmuNames)
{
    const Skeleton &s = cmu();
    EXPECT_EQ(side(s, "LeftHip"), BodySide::Left);
    EXPECT_EQ(side(s, "RightCollar"), BodySide::Right);
    EXPECT_EQ(side(s, "LHipJoint"), BodySide::Left);
    EXPECT_EQ(side(s, "RThumb"), BodySide::Right);
    EXPECT_EQ(side(s, "lhand"), BodySide::Left);
    EXPECT_EQ(side(s, "rhand"), BodySide::Right);
    // A lower-case l without an r-twin is no side: lowerback, lowerneck.
    EXPECT_EQ(side(s, "lowerback"), BodySide::Centre);
    EXPECT_EQ(side(s, "lowerneck"), BodySide::Centre);
    EXPECT_EQ(side(s, "Hips"), BodySide::Centre);
    EXPECT_EQ(side(s, "Head"), BodySide::Centre);
    EXPECT_EQ(counterpart(s, "LeftShoulder"), "RightShoulder");
    EXPECT_EQ(counterpart(s, "RHipJoint"), "LHipJoint");
    EXPECT_EQ(counterpart(s, "lhand"), "rhand");
    EXPECT_EQ(counterpart(s, "LFingers"), "RFingers");
    EXPECT_EQ(counterpart(s, "Chest"), "-");
}

TEST(BodyParts, SidesAndCounterpartsOfTheBandaiNames)
{
    const Skeleton &s = bandai();
    EXPECT_EQ(side(s, "Shoulder_L"), BodySide::Left);
    EXPECT_EQ(side(s, "Toes_R"), BodySide::Right);
    EXPECT_EQ(side(s, "joint_Root"), BodySide::Centre);
    EXPECT_EQ(side(s, "Spine"), BodySide::Centre);
    EXPECT_EQ(counterpart(s, "UpperArm_L"), "UpperArm_R");
    EXPECT_EQ(counterpart(s, "Foot_R"), "Foot_L");
}

TEST(BodyParts, CmuPartsAreTheExpectedSubtrees)
{
    const Skeleton &s = cmu();
    EXPECT_EQ(partNames(s, BodyPart::LeftArm),
              (std::vector<std::string>{"LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist", "lhand", "LFingers",
                                        "LThumb"}));
    EXPECT_EQ(partNames(s, BodyPart::RightArm),
              (std::vector<std::string>{"RightCollar", "RightShoulder", "RightElbow", "RightWrist", "rhand",
                                        "RFingers", "RThumb"}));
    EXPECT_EQ(partNames(s, BodyPart::RightLeg),
              (std::vector<std::string>{"RHipJoint", "RightHip", "RightKnee", "RightAnkle", "RightToe"}));
    EXPECT_EQ(partNames(s, BodyPart::LeftLeg),
              (std::vector<std::string>{"LHipJoint", "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe"}));
    EXPECT_EQ(partNames(s, BodyPart::HeadNeck), (std::vector<std::string>{"lowerneck", "Neck", "Head"}));
}

TEST(BodyParts, BandaiPartsAreTheExpectedSubtrees)
{
    const Skeleton &s = bandai();
    EXPECT_EQ(partNames(s, BodyPart::LeftArm),
              (std::vector<std::string>{"Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L"}));
    EXPECT_EQ(partNames(s, BodyPart::RightLeg),
              (std::vector<std::string>{"UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"}));
    EXPECT_EQ(partNames(s, BodyPart::HeadNeck), (std::vector<std::string>{"Neck", "Head"}));
}

TEST(BodyParts, MasksJoinTheirPartsInSkeletonOrder)
{
    const Skeleton &s = bandai();
    EXPECT_EQ(names(s, host::bodyMaskJoints(s, host::bodyMaskByName("both-arms"))),
              (std::vector<std::string>{"Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L", "Shoulder_R", "UpperArm_R",
                                        "LowerArm_R", "Hand_R"}));
    const std::vector<host::BodyMask> masks = host::defaultBodyMasks();
    ASSERT_EQ(masks.size(), 4u);
    EXPECT_EQ(masks[0].name, "left-arm");
    EXPECT_EQ(masks[1].name, "right-leg");
    EXPECT_EQ(masks[2].name, "both-arms");
    EXPECT_EQ(masks[3].name, "head-neck");
    try {
        host::bodyMaskByName("left-foot");
        FAIL() << "no error";
    } catch (const std::runtime_error &e) {
        EXPECT_EQ(std::string(e.what()),
                  "unknown body mask 'left-foot' (known: left-arm, right-arm, left-leg, right-leg, both-arms, "
                  "both-legs, head-neck)");
    }
}

TEST(BodyParts, StructureTellsArmsFromLegsWhenNamesDoNot)
{
    // No limb words: the left chain hanging further from the root is the arm.
    const Skeleton s = skeletonFrom("ROOT Pelvis\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                    " JOINT A_L\n {\n  OFFSET 1 -1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                    "  End Site\n  {\n   OFFSET 0 -5 0\n  }\n }\n"
                                    " JOINT Torso\n {\n  OFFSET 0 5 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                    "  JOINT C_L\n  {\n   OFFSET 2 1 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                    "   End Site\n   {\n    OFFSET 4 0 0\n   }\n  }\n }\n}\n",
                                    "parts-structure");
    EXPECT_EQ(std::string(s.joint(host::bodyPartRoot(s, BodyPart::LeftArm)).name), "C_L");
    EXPECT_EQ(std::string(s.joint(host::bodyPartRoot(s, BodyPart::LeftLeg)).name), "A_L");
    try {
        host::bodyPartRoot(s, BodyPart::HeadNeck);
        FAIL() << "no error";
    } catch (const std::runtime_error &e) {
        EXPECT_EQ(std::string(e.what()),
                  "cannot find the head and neck of the skeleton: no centre joint named neck or head");
    }
    try {
        host::bodyPartRoot(s, BodyPart::RightArm);
        FAIL() << "no error";
    } catch (const std::runtime_error &e) {
        EXPECT_NE(std::string(e.what()).find("cannot find the right arm"), std::string::npos) << e.what();
    }
}

TEST(BodyParts, HeadAndNeckLeaveOutShouldersHangingFromTheNeck)
{
    const Skeleton s = skeletonFrom("ROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                    " JOINT Neck\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                    "  JOINT Head\n  {\n   OFFSET 0 3 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                    "   End Site\n   {\n    OFFSET 0 3 0\n   }\n  }\n"
                                    "  JOINT LeftShoulder\n  {\n   OFFSET 2 0 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                    "   JOINT LeftHand\n   {\n    OFFSET 5 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                    "    End Site\n    {\n     OFFSET 1 0 0\n    }\n   }\n  }\n }\n}\n",
                                    "parts-neck");
    EXPECT_EQ(partNames(s, BodyPart::HeadNeck), (std::vector<std::string>{"Neck", "Head"}));
    EXPECT_EQ(partNames(s, BodyPart::LeftArm), (std::vector<std::string>{"LeftShoulder", "LeftHand"}));
}

}  // namespace
}  // namespace eigentrack
