#include "eigentrack/host/mirror.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "eigentrack/kinematics.hpp"
#include "test_data.hpp"

namespace eigentrack {
namespace {

const host::Motion &cmu()
{
    static const host::Motion motion = host::loadMotion(test::dataPath("cmu/131_01.bvh"));
    return motion;
}

std::string errorOf(const Skeleton &skeleton, double tolerance)
{
    try {
        host::findMirrorSymmetry(skeleton, tolerance);
    } catch (const std::runtime_error &e) {
        return e.what();
    }
    return "no error";
}

// Exactly symmetric about x: arms and legs, with a 6-channel root.
const char kSymmetric[] = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n"
                          " CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                          " JOINT Chest\n {\n  OFFSET 0 10 1\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
                          "  JOINT LeftArm\n  {\n   OFFSET 4 2 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
                          "   JOINT LeftHand\n   {\n    OFFSET 9 0 1\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
                          "    End Site\n    {\n     OFFSET 2 0 0\n    }\n   }\n  }\n"
                          "  JOINT RightArm\n  {\n   OFFSET -4 2 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
                          "   JOINT RightHand\n   {\n    OFFSET -9 0 1\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
                          "    End Site\n    {\n     OFFSET -2 0 0\n    }\n   }\n  }\n }\n"
                          " JOINT LeftLeg\n {\n  OFFSET 2 -1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
                          "  End Site\n  {\n   OFFSET 0 -15 2\n  }\n }\n"
                          " JOINT RightLeg\n {\n  OFFSET -2 -1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
                          "  End Site\n  {\n   OFFSET 0 -15 2\n  }\n }\n}\n"
                          "MOTION\nFrames: 2\nFrame Time: 0.0333333\n"
                          "1 2 3 10 20 30 5 -7 9 40 -30 20 10 15 -5 -20 35 10 5 0 -3 30 -20 10 -15 25 5\n"
                          "-4 5 6 -50 60 170 -3 17 -9 100 -80 -120 -10 5 45 0 -35 160 -60 10 30 3 7 -11 80 -5 -95\n";

host::Motion symmetricMotion()
{
    const std::string dir = test::makeTempDir("mirror");
    return host::loadMotion(test::writeFile(dir + "/symmetric.bvh", kSymmetric));
}

TEST(Mirror, CmuIsSymmetricAboutXWithinItsSubjectsAsymmetry)
{
    const Skeleton &s = cmu().skeleton;
    const host::MirrorSymmetry symmetry = host::findMirrorSymmetry(s);
    EXPECT_EQ(symmetry.axis, 0);
    EXPECT_EQ(symmetry.counterpart[static_cast<std::size_t>(s.find("LeftHip"))], s.find("RightHip"));
    EXPECT_EQ(symmetry.counterpart[static_cast<std::size_t>(s.find("rhand"))], s.find("lhand"));
    EXPECT_EQ(symmetry.counterpart[static_cast<std::size_t>(s.find("Chest"))], s.find("Chest"));
    // By hand: LeftShoulder (3.05381, 1.47088, -0.01697) against the image of
    // RightShoulder (2.83695, 1.31619, -0.22674) differ by 0.33906, 10.003% of
    // the longer offset (3.38961); every other pair is closer.
    EXPECT_NEAR(symmetry.worstError, 0.100028, 1e-6);
    EXPECT_EQ(symmetry.worstPlace, "LeftShoulder and RightShoulder");
}

TEST(Mirror, ATighterToleranceNamesThePairThatBreaksIt)
{
    EXPECT_EQ(errorOf(cmu().skeleton, 0.05),
              "cannot mirror: the rest offsets of LeftShoulder and RightShoulder are not mirror images (4 of the "
              "pairs and centre joints break the symmetry about the best axis, x; this one by 10.0% of the offset, tolerance 5.0%)");
}

TEST(Mirror, BandaiJointFramesAreNotMirrorImagesAboutOneAxis)
{
    const host::Motion bandai = host::loadMotion(test::dataPath("bandai/dataset-1_walk_normal_001.bvh"));
    const std::string error = errorOf(bandai.skeleton, host::kDefaultMirrorTolerance);
    EXPECT_EQ(error.rfind("cannot mirror: the rest offsets of ", 0), 0u) << error;
    EXPECT_NE(error.find("are not mirror images"), std::string::npos) << error;
}

TEST(Mirror, ASideJointWithoutCounterpartIsAnError)
{
    const std::string dir = test::makeTempDir("mirror-lonely");
    const host::Motion motion = host::loadMotion(test::writeFile(
        dir + "/lonely.bvh", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
                             " JOINT LeftArm\n {\n  OFFSET 3 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
                             "  End Site\n  {\n   OFFSET 3 0 0\n  }\n }\n}\nMOTION\nFrames: 1\n"
                             "Frame Time: 0.0333333\n0 0 0 0 0 0\n"));
    EXPECT_EQ(errorOf(motion.skeleton, 0.15), "cannot mirror: joint 'LeftArm' has no counterpart on the other side");
}

TEST(Mirror, MirroringTwiceIsTheIdentity)
{
    const host::Motion &motion = cmu();
    const host::MirrorSymmetry symmetry = host::findMirrorSymmetry(motion.skeleton);
    Pose pose, once, twice;
    for (int f : {0, 300, 700}) {
        poseFromChannels(motion.skeleton, motion.frames[static_cast<std::size_t>(f)].data(), pose);
        host::mirrorPose(symmetry, motion.skeleton, pose, once);
        host::mirrorPose(symmetry, motion.skeleton, once, twice);
        for (int j = 0; j < motion.skeleton.jointCount(); ++j) {
            EXPECT_EQ(twice.rotation[j].coeffs(), pose.rotation[j].coeffs()) << j;
            EXPECT_EQ(twice.translation[j], pose.translation[j]) << j;
        }
    }
    // Through BVH channels (Euler angles) as well: the same rotations.
    const host::Motion back = host::mirrorMotion(host::mirrorMotion(motion, symmetry), symmetry);
    ASSERT_EQ(back.frameCount(), motion.frameCount());
    Pose original, returned;
    for (int f = 0; f < motion.frameCount(); f += 97) {
        poseFromChannels(motion.skeleton, motion.frames[static_cast<std::size_t>(f)].data(), original);
        poseFromChannels(back.skeleton, back.frames[static_cast<std::size_t>(f)].data(), returned);
        for (int j = 0; j < motion.skeleton.jointCount(); ++j)
            EXPECT_NEAR(std::fabs(original.rotation[j].dot(returned.rotation[j])), 1.0, 1e-12) << f << " " << j;
        EXPECT_NEAR((original.translation[0] - returned.translation[0]).norm(), 0.0, 1e-9);
    }
}

TEST(Mirror, TheMirroredBodyIsTheMirrorImageOfTheBody)
{
    // On an exactly symmetric skeleton every point of the mirrored pose is
    // the reflection (x ↦ −x) of its counterpart's point in the original.
    const host::Motion motion = symmetricMotion();
    const Skeleton &s = motion.skeleton;
    const host::MirrorSymmetry symmetry = host::findMirrorSymmetry(s);
    EXPECT_EQ(symmetry.axis, 0);
    EXPECT_EQ(symmetry.worstError, 0.0);
    Pose pose, image;
    WorldPose world, mirrored;
    for (const auto &frame : motion.frames) {
        poseFromChannels(s, frame.data(), pose);
        host::mirrorPose(symmetry, s, pose, image);
        forwardKinematics(s, pose, world);
        forwardKinematics(s, image, mirrored);
        for (int j = 0; j < s.jointCount(); ++j) {
            const int k = symmetry.counterpart[static_cast<std::size_t>(j)];
            Eigen::Vector3d expected = world.joint[k].t;
            expected.x() = -expected.x();
            EXPECT_NEAR((mirrored.joint[j].t - expected).norm(), 0.0, 1e-9) << s.joint(j).name;
            if (!s.joint(j).hasEndSite) continue;
            Eigen::Vector3d end = world.joint[k].apply(s.joint(k).endSite);
            end.x() = -end.x();
            EXPECT_NEAR((mirrored.joint[j].apply(s.joint(j).endSite) - end).norm(), 0.0, 1e-9) << s.joint(j).name;
        }
    }
}

}  // namespace
}  // namespace eigentrack
