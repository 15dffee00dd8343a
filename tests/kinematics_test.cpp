#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "eigentrack/bvh.hpp"
#include "eigentrack/kinematics.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

struct Model {
    BvhReader reader;
    std::vector<double> firstFrame;
};

void loadModel(const std::string &path, Model &m)
{
    ASSERT_TRUE(m.reader.open(path.c_str()).isOk()) << path;
    m.firstFrame.resize(m.reader.skeleton().channelCount());
    ASSERT_TRUE(m.reader.readFrame(m.firstFrame.data()).isOk());
}

// A random pose: the clip's first frame with every free joint rotated by up
// to ~30° and the root moved.
Pose randomPose(const Skeleton &s, const ParameterLayout &layout, const std::vector<double> &frame, std::mt19937 &rng)
{
    Pose pose;
    poseFromChannels(s, frame.data(), pose);
    std::normal_distribution<double> n(0, 0.3);
    PoseVector delta(layout.count());
    for (int p = 0; p < layout.count(); ++p) delta[p] = n(rng);
    applyIncrement(layout, delta, pose);
    return pose;
}

}  // namespace

class JacobianVsFiniteDifferences : public ::testing::TestWithParam<const char *> {};

TEST_P(JacobianVsFiniteDifferences, ForRandomPosesAndBodyPoints)
{
    Model m;
    loadModel(test::dataPath(GetParam()), m);
    const Skeleton &s = m.reader.skeleton();
    auto layout = ParameterLayout::create(s);
    ASSERT_TRUE(layout.isOk()) << layout.status().message();
    std::mt19937 rng(11);
    std::normal_distribution<double> n(0, 5.0);
    WorldPose world, plus, minus;
    PointJacobian J;
    const double h = 1e-6;
    double worst = 0, scale = 0;
    for (int trial = 0; trial < 5; ++trial) {
        const Pose pose = randomPose(s, *layout, m.firstFrame, rng);
        forwardKinematics(s, pose, world);
        for (int joint = 0; joint < s.jointCount(); ++joint) {
            const Eigen::Vector3d local(n(rng), n(rng), n(rng));  // body-fixed point in the joint's frame
            const Eigen::Vector3d p = world.joint[joint].apply(local);
            pointJacobian(s, *layout, world, joint, p, J);
            ASSERT_EQ(J.cols(), layout->count());
            for (int k = 0; k < layout->count(); ++k) {
                PoseVector e = PoseVector::Zero(layout->count());
                e[k] = h;
                Pose a = pose, b = pose;
                applyIncrement(*layout, e, a);
                applyIncrement(*layout, -e, b);
                forwardKinematics(s, a, plus);
                forwardKinematics(s, b, minus);
                const Eigen::Vector3d fd = (plus.joint[joint].apply(local) - minus.joint[joint].apply(local)) / (2 * h);
                worst = std::max(worst, (fd - J.col(k)).norm());
                scale = std::max(scale, fd.norm());
            }
        }
    }
    EXPECT_LT(worst, 1e-5 * std::max(1.0, scale)) << GetParam() << " largest column " << scale;
}

INSTANTIATE_TEST_SUITE_P(BundledSkeletons, JacobianVsFiniteDifferences,
                         ::testing::Values("cmu/131_01.bvh", "bandai/dataset-1_walk_normal_001.bvh"));

TEST(ForwardKinematics, ComposesOffsetsAndRotationsDownTheChain)
{
    Skeleton s;
    Joint root, child, grandchild;
    std::snprintf(root.name, sizeof(root.name), "root");
    std::snprintf(child.name, sizeof(child.name), "child");
    std::snprintf(grandchild.name, sizeof(grandchild.name), "grandchild");
    child.parent = 0;
    child.offset = {0, 10, 0};
    grandchild.parent = 1;
    grandchild.offset = {5, 0, 0};
    ASSERT_TRUE(s.addJoint(root).isOk());
    ASSERT_TRUE(s.addJoint(child).isOk());
    ASSERT_TRUE(s.addJoint(grandchild).isOk());
    Pose pose = Pose::rest(s);
    pose.translation[0] = {1, 2, 3};
    pose.rotation[1] = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
    WorldPose world;
    forwardKinematics(s, pose, world);
    EXPECT_LT((world.joint[1].t - Eigen::Vector3d(1, 12, 3)).norm(), 1e-12);
    // The child's 90° turn about z swings the grandchild's +x offset to +y.
    EXPECT_LT((world.joint[2].t - Eigen::Vector3d(1, 17, 3)).norm(), 1e-12);
}

TEST(PointJacobian, IsZeroForParametersOutsideThePointsChain)
{
    Model m;
    loadModel(test::dataPath("cmu/131_01.bvh"), m);
    const Skeleton &s = m.reader.skeleton();
    auto layout = ParameterLayout::create(s);
    ASSERT_TRUE(layout.isOk());
    Pose pose;
    poseFromChannels(s, m.firstFrame.data(), pose);
    WorldPose world;
    forwardKinematics(s, pose, world);
    const int hand = s.find("LeftWrist");
    PointJacobian J;
    pointJacobian(s, *layout, world, hand, world.joint[hand].t + Eigen::Vector3d(1, 0, 0), J);
    EXPECT_EQ(J.middleCols<3>(layout->rotationOffset(s.find("RightKnee"))).norm(), 0.0);
    EXPECT_GT(J.middleCols<3>(layout->rotationOffset(s.find("LeftElbow"))).norm(), 0.0);
}
