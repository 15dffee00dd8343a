// host::applyPoseOffset, the known error that `track --one-step-offset`
// and the contraction test put into a pair of poses.
#include "eigentrack/host/pose_offset.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "eigentrack/host/motion.hpp"
#include "test_data.hpp"

namespace eigentrack {
namespace {

struct Pair {
    host::Motion motion;
    ParameterLayout layout;
    Pose current, previous;
};

Pair cmuPair()
{
    Pair p{host::loadMotion(test::dataPath("cmu/131_01.bvh")), {}, {}, {}};
    Expected<ParameterLayout> layout = ParameterLayout::create(p.motion.skeleton);
    EXPECT_TRUE(layout.status().isOk()) << layout.status().message();
    p.layout = *layout;
    poseFromChannels(p.motion.skeleton, p.motion.frames[41].data(), p.current);
    poseFromChannels(p.motion.skeleton, p.motion.frames[40].data(), p.previous);
    return p;
}

double angleBetween(const Eigen::Quaterniond &a, const Eigen::Quaterniond &b)
{
    return Eigen::AngleAxisd(a.inverse() * b).angle();
}

TEST(PoseOffset, TurnsEveryFreeJointByTheAngleAndMovesTheRootByTheDistance)
{
    const Pair truth = cmuPair();
    Pair off = truth;
    host::PoseOffset offset;
    offset.rotationRad = 0.2;
    offset.rootTranslation = 3.0;
    offset.seed = 7;
    host::applyPoseOffset(off.motion.skeleton, off.layout, offset, off.current, off.previous);
    const Skeleton &skeleton = truth.motion.skeleton;
    const int root = truth.layout.rootJoint();
    int turned = 0;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const bool free = truth.layout.rotationOffset(j) >= 0;
        const double expected = free ? 0.2 : 0.0;
        const char *name = skeleton.joint(j).name;
        EXPECT_NEAR(angleBetween(truth.current.rotation[j], off.current.rotation[j]), expected, 1e-9) << name;
        EXPECT_NEAR(angleBetween(truth.previous.rotation[j], off.previous.rotation[j]), expected, 1e-9) << name;
        // The same turn for both: the change between the two poses is the
        // truth's, seen from the turned frame.
        const Eigen::Quaterniond turn = truth.current.rotation[j].inverse() * off.current.rotation[j];
        EXPECT_NEAR(angleBetween(truth.previous.rotation[j] * turn, off.previous.rotation[j]), 0.0, 1e-9);
        if (j != root) {
            EXPECT_EQ(off.current.translation[j], truth.current.translation[j]);
        }
        turned += free;
    }
    EXPECT_GT(turned, 10);
    const Eigen::Vector3d shift = off.current.translation[root] - truth.current.translation[root];
    EXPECT_NEAR(shift.norm(), 3.0, 1e-9);
    EXPECT_NEAR((off.previous.translation[root] - truth.previous.translation[root] - shift).norm(), 0.0, 1e-12);
}

TEST(PoseOffset, TheSameSeedGivesTheSameOffsetAndAnotherSeedAnother)
{
    const Pair truth = cmuPair();
    Pair a = truth, b = truth, c = truth;
    host::PoseOffset offset;
    offset.rotationRad = 0.1;
    offset.seed = 3;
    host::applyPoseOffset(a.motion.skeleton, a.layout, offset, a.current, a.previous);
    host::applyPoseOffset(b.motion.skeleton, b.layout, offset, b.current, b.previous);
    offset.seed = 4;
    host::applyPoseOffset(c.motion.skeleton, c.layout, offset, c.current, c.previous);
    const int root = truth.layout.rootJoint();
    EXPECT_EQ(a.current.rotation[root].coeffs(), b.current.rotation[root].coeffs());
    EXPECT_GT(angleBetween(a.current.rotation[root], c.current.rotation[root]), 1e-3);
    // No distance, no shift.
    EXPECT_EQ(a.current.translation[root], truth.current.translation[root]);
}

}  // namespace
}  // namespace eigentrack
