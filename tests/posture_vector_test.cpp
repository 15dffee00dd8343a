// The posture vector: which joints it holds, its round trip through a pose,
// and the rotation mean its references come from.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eigentrack/bvh.hpp"
#include "eigentrack/posture.hpp"
#include "posture_fixtures.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;

TEST(PostureLayout, HoldsTheFreeJointsBelowTheRootOfTheCmuSkeleton)
{
    BvhReader reader;
    ASSERT_TRUE(reader.open(test::dataPath("cmu/131_01.bvh").c_str()));
    const Skeleton &s = reader.skeleton();
    Expected<ParameterLayout> layout = ParameterLayout::create(s);
    ASSERT_TRUE(layout);
    Expected<PostureLayout> posture = PostureLayout::create(s, *layout);
    ASSERT_TRUE(posture) << posture.status().message();
    EXPECT_EQ(posture->offsetOf(layout->rootJoint()), -1);
    int free = 0;
    for (int j = 0; j < s.jointCount(); ++j) free += layout->isFree(j) && j != layout->rootJoint();
    EXPECT_EQ(posture->jointCount(), free);
    EXPECT_EQ(posture->size(), 3 * free);
    EXPECT_EQ(posture->offsetOf(s.find("LeftKnee")), 3 * [&] {
        for (int i = 0; i < posture->jointCount(); ++i)
            if (posture->joint(i) == s.find("LeftKnee")) return i;
        return -1;
    }());
}

TEST(PostureLayout, RoundTripsAPoseThroughTheVectorWithReferences)
{
    test::ThreeJointModel model = test::threeJointModel();
    ASSERT_EQ(model.layout.size(), 9);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> angle(-1.0, 1.0);
    for (int i = 0; i < 3; ++i)
        model.layout.setReference(i, expRotation(Eigen::Vector3d(angle(rng), angle(rng), angle(rng))));
    Pose pose = Pose::rest(model.skeleton);
    for (int j = 1; j < 4; ++j) pose.rotation[j] = expRotation(Eigen::Vector3d(angle(rng), angle(rng), angle(rng)));
    PostureVector x;
    model.layout.postureFromPose(pose, x);
    Pose back = Pose::rest(model.skeleton);
    model.layout.applyPosture(x, back);
    for (int j = 1; j < 4; ++j) EXPECT_LT(pose.rotation[j].angularDistance(back.rotation[j]), 1e-12) << j;
    EXPECT_TRUE(back.rotation[0].isApprox(Eigen::Quaterniond::Identity()));  // the root is not in the vector
}

TEST(PostureLayout, MeasuresFromTheReferenceSoThatLargeRotationsDoNotWrap)
{
    test::ThreeJointModel model = test::threeJointModel();
    // A joint that always sits near 179° from its rest: relative to the rest
    // the log map would flip between +179° and −179°.
    const Eigen::Quaterniond nearFlip = expRotation(Eigen::Vector3d(0, 0, 179.0 * M_PI / 180.0));
    model.layout.setReference(0, nearFlip);
    Pose pose = Pose::rest(model.skeleton);
    pose.rotation[1] = nearFlip * expRotation(Eigen::Vector3d(0, 0, 0.05));
    PostureVector x;
    model.layout.postureFromPose(pose, x);
    EXPECT_NEAR(x[2], 0.05, 1e-12);
}

TEST(PostureLayout, FromNamesNamesTheMissingJoint)
{
    test::ThreeJointModel model = test::threeJointModel();
    const char *names[] = {"Spine", "Tail"};
    Expected<PostureLayout> layout = PostureLayout::fromNames(model.skeleton, names, 2);
    ASSERT_FALSE(layout);
    EXPECT_STREQ(layout.status().message(), "skeleton has no joint 'Tail'");
    const char *root[] = {"Hips"};  // six channels, three of them rotations: accepted
    EXPECT_TRUE(PostureLayout::fromNames(model.skeleton, root, 1));
    const char *twice[] = {"Spine", "Spine"};
    EXPECT_STREQ(PostureLayout::fromNames(model.skeleton, twice, 2).status().message(),
                 "joint 'Spine' is listed twice");
}

TEST(PostureLayout, HidesNamedJointsAndRejectsOthers)
{
    test::ThreeJointModel model = test::threeJointModel();
    PostureMask mask = PostureMask::all(9);
    ASSERT_TRUE(model.layout.hideJoints(model.skeleton, "Neck,Leg", mask));
    EXPECT_EQ(mask.observedCount(9), 3);
    EXPECT_TRUE(mask.observed[0] && mask.observed[2]);
    EXPECT_FALSE(mask.observed[3] || mask.observed[8]);
    EXPECT_STREQ(model.layout.hideJoints(model.skeleton, "Neck,Arm", mask).message(), "skeleton has no joint 'Arm'");
    EXPECT_STREQ(model.layout.hideJoints(model.skeleton, "Hips", mask).message(),
                 "joint 'Hips' is not a posture joint (fixed, or the root)");
}

TEST(RotationMean, IgnoresTheSignOfEachQuaternion)
{
    const Eigen::Quaterniond q = expRotation(Eigen::Vector3d(0.3, -0.2, 0.9));
    RotationMean mean;
    mean.add(q);
    Eigen::Quaterniond negated = q;
    negated.coeffs() = -q.coeffs();
    mean.add(negated);
    EXPECT_LT(mean.mean().angularDistance(q), 1e-9);
}

TEST(RotationMean, OfSymmetricRotationsIsTheMiddleAndMergesByAddition)
{
    const Eigen::Quaterniond middle = expRotation(Eigen::Vector3d(1.0, 0.5, 0.0));
    RotationMean a, b;
    a.add(middle * expRotation(Eigen::Vector3d(0, 0, 0.4)));
    b.add(middle * expRotation(Eigen::Vector3d(0, 0, -0.4)));
    a.merge(b);
    EXPECT_EQ(a.count(), 2);
    EXPECT_LT(a.mean().angularDistance(middle), 1e-9);
    EXPECT_TRUE(RotationMean().mean().isApprox(Eigen::Quaterniond::Identity()));
}

}  // namespace
