#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "eigentrack/bvh.hpp"
#include "eigentrack/pose.hpp"
#include "skeleton_builder.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Clip {
    BvhReader reader;
    std::vector<std::vector<double>> frames;
};

void loadClip(const std::string &path, Clip &clip, int maxFrames = 1 << 30)
{
    ASSERT_TRUE(clip.reader.open(path.c_str()).isOk()) << path;
    const int n = std::min(clip.reader.frameCount(), maxFrames);
    for (int f = 0; f < n; ++f) {
        std::vector<double> v(clip.reader.skeleton().channelCount());
        ASSERT_TRUE(clip.reader.readFrame(v.data()).isOk());
        clip.frames.push_back(std::move(v));
    }
}

const int kOrders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};

double angleBetween(const Eigen::Quaterniond &a, const Eigen::Quaterniond &b)
{
    return logRotation(a.inverse() * b).norm();
}

}  // namespace

TEST(Euler, DecompositionReproducesTheRotationForEveryOrder)
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI), middle(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
    for (const auto &axes : kOrders) {
        for (int trial = 0; trial < 200; ++trial) {
            const Eigen::Vector3d e(angle(rng), middle(rng), angle(rng));
            const Eigen::Quaterniond q = eulerToRotation(axes, e);
            const Eigen::Vector3d back = rotationToEuler(axes, q, e);
            EXPECT_NEAR((back - e).cwiseAbs().maxCoeff(), 0.0, 1e-9)
                << "order " << axes[0] << axes[1] << axes[2];
        }
    }
}

TEST(Euler, GimbalLockStillReproducesTheRotation)
{
    for (const auto &axes : kOrders) {
        for (double b : {M_PI / 2, -M_PI / 2}) {
            const Eigen::Vector3d e(0.3, b, -0.7);
            const Eigen::Quaterniond q = eulerToRotation(axes, e);
            const Eigen::Vector3d back = rotationToEuler(axes, q, Eigen::Vector3d(0.3, b, 0));
            EXPECT_LT(angleBetween(q, eulerToRotation(axes, back)), 1e-7);
            EXPECT_NEAR(back[0], 0.3, 1e-9);  // the free angle stays at the reference
        }
    }
}

TEST(Euler, PicksTheEquivalentTripleNearestTheReference)
{
    const int axes[3] = {2, 0, 1};
    // 350° on the first axis is -10° modulo 360°; near a reference of 340° it stays 350°.
    const Eigen::Vector3d e(350 * kDeg, 20 * kDeg, -170 * kDeg);
    const Eigen::Quaterniond q = eulerToRotation(axes, e);
    const Eigen::Vector3d near = rotationToEuler(axes, q, Eigen::Vector3d(340, 25, -175) * kDeg);
    EXPECT_NEAR((near - e).norm(), 0.0, 1e-9);
    const Eigen::Vector3d principal = rotationToEuler(axes, q, Eigen::Vector3d::Zero());
    EXPECT_NEAR(principal[0], -10 * kDeg, 1e-9);
    // The second branch (a+π, π−b, c+π) is chosen when the reference is there.
    const Eigen::Vector3d other(e[0] + M_PI, M_PI - e[1], e[2] + M_PI);
    const Eigen::Vector3d nearOther = rotationToEuler(axes, q, other);
    EXPECT_NEAR((nearOther - other).norm(), 0.0, 1e-9);
}

TEST(ExpLog, AreInverseAndExpMatchesAngleAxis)
{
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0, 1);
    for (int i = 0; i < 100; ++i) {
        Eigen::Vector3d w(n(rng), n(rng), n(rng));
        if (w.norm() > 3.0) w *= 3.0 / w.norm();
        EXPECT_LT((logRotation(expRotation(w)) - w).norm(), 1e-10);
        const Eigen::Quaterniond ref(Eigen::AngleAxisd(w.norm(), w.normalized()));
        EXPECT_LT(angleBetween(expRotation(w), ref), 1e-12);
    }
    EXPECT_LT((logRotation(expRotation(Eigen::Vector3d(1e-14, 0, 0)))).norm(), 1e-13);
}

class ChannelRoundTrip : public ::testing::TestWithParam<const char *> {};

TEST_P(ChannelRoundTrip, EveryFrameReturnsWithin1e4Degrees)
{
    Clip clip;
    loadClip(test::dataPath(GetParam()), clip);
    const Skeleton &skeleton = clip.reader.skeleton();
    Pose pose;
    std::vector<double> back(skeleton.channelCount());
    double worst = 0;
    for (const auto &frame : clip.frames) {
        poseFromChannels(skeleton, frame.data(), pose);
        channelsFromPose(skeleton, pose, frame.data(), back.data());
        for (int c = 0; c < skeleton.channelCount(); ++c) worst = std::max(worst, std::abs(back[c] - frame[c]));
    }
    EXPECT_LT(worst, 1e-4) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(BundledSkeletons, ChannelRoundTrip,
                         ::testing::Values("cmu/131_01.bvh", "bandai/dataset-1_walk_normal_001.bvh",
                                           "bandai/dataset-1_kick_normal_001.bvh"));

TEST(Pose, ChannelsComposeInListedOrder)
{
    // Zrotation Xrotation Yrotation is R = Rz·Rx·Ry (interfaces.md).
    Skeleton skeleton;
    ASSERT_TRUE(skeleton.addJoint(test::joint("root", -1, {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation}))
                    .isOk());
    const double v[3] = {30, 40, 50};
    Pose pose;
    poseFromChannels(skeleton, v, pose);
    const Eigen::Matrix3d expected = (Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitX()) *
                                      Eigen::AngleAxisd(50 * kDeg, Eigen::Vector3d::UnitY()))
                                         .toRotationMatrix();
    EXPECT_LT((pose.rotation[0].toRotationMatrix() - expected).norm(), 1e-12);
}

TEST(ParameterLayout, DefaultFixedJointsOnTheBundledSkeletons)
{
    Clip cmu, bandai;
    loadClip(test::dataPath("cmu/131_01.bvh"), cmu, 1);
    loadClip(test::dataPath("bandai/dataset-1_walk_normal_001.bvh"), bandai, 1);

    auto layoutCmu = ParameterLayout::create(cmu.reader.skeleton());
    ASSERT_TRUE(layoutCmu.isOk()) << layoutCmu.status().message();
    const Skeleton &s = cmu.reader.skeleton();
    EXPECT_EQ(layoutCmu->rootJoint(), s.find("Hips"));
    EXPECT_EQ(layoutCmu->translationOffset(), 0);
    EXPECT_FALSE(layoutCmu->isFree(s.find("LFingers")));
    EXPECT_FALSE(layoutCmu->isFree(s.find("RThumb")));
    EXPECT_FALSE(layoutCmu->isFree(s.find("LeftToe")));
    EXPECT_TRUE(layoutCmu->isFree(s.find("LeftKnee")));

    auto layoutBandai = ParameterLayout::create(bandai.reader.skeleton());
    ASSERT_TRUE(layoutBandai.isOk()) << layoutBandai.status().message();
    const Skeleton &b = bandai.reader.skeleton();
    EXPECT_EQ(layoutBandai->rootJoint(), b.find("Hips"));  // joint_Root is the extra root
    EXPECT_FALSE(layoutBandai->isFree(b.find("joint_Root")));
    EXPECT_FALSE(layoutBandai->isFree(b.find("Toes_L")));
    // Hips: 3 translation + 3 rotation; 18 more free joints (22 less joint_Root, Hips, two toes).
    EXPECT_EQ(layoutBandai->count(), 6 + 3 * 18);
    for (int p = 0; p < layoutBandai->count(); ++p) EXPECT_TRUE(layoutBandai->isFree(layoutBandai->jointOfParameter(p)));
}

TEST(ParameterLayout, RejectsUnknownFixedJointAndDisconnectedFreeJoints)
{
    Clip cmu;
    loadClip(test::dataPath("cmu/131_01.bvh"), cmu, 1);
    const Skeleton &s = cmu.reader.skeleton();
    bool fixed[kMaxJoints] = {};
    Status st = markFixedJoints(s, "LeftKnee,NoSuchJoint", fixed);
    ASSERT_FALSE(st.isOk());
    EXPECT_NE(std::string(st.message()).find("NoSuchJoint"), std::string::npos);

    bool onlyTwo[kMaxJoints];
    for (int j = 0; j < s.jointCount(); ++j) onlyTwo[j] = true;
    onlyTwo[s.find("LeftKnee")] = false;
    onlyTwo[s.find("RightKnee")] = false;
    auto layout = ParameterLayout::create(s, onlyTwo);
    ASSERT_FALSE(layout.isOk());
    EXPECT_NE(std::string(layout.status().message()).find("RightKnee"), std::string::npos);
}

TEST(ApplyIncrement, RotatesAboutTheJointsOwnAxes)
{
    Clip cmu;
    loadClip(test::dataPath("cmu/131_01.bvh"), cmu, 1);
    const Skeleton &s = cmu.reader.skeleton();
    auto layout = ParameterLayout::create(s);
    ASSERT_TRUE(layout.isOk());
    Pose pose;
    poseFromChannels(s, cmu.frames[0].data(), pose);
    const int knee = s.find("LeftKnee");
    const Eigen::Quaterniond before = pose.rotation[knee];
    const Eigen::Vector3d before_t = pose.translation[layout->rootJoint()];
    PoseVector delta = PoseVector::Zero(layout->count());
    delta.segment<3>(layout->rotationOffset(knee)) = Eigen::Vector3d(0.1, -0.2, 0.05);
    delta.segment<3>(0) = Eigen::Vector3d(1, 2, 3);
    applyIncrement(*layout, delta, pose);
    EXPECT_LT(angleBetween(pose.rotation[knee], before * expRotation(Eigen::Vector3d(0.1, -0.2, 0.05))), 1e-12);
    EXPECT_LT((pose.translation[layout->rootJoint()] - before_t - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
}
