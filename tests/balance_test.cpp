#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "eigentrack/balance.hpp"
#include "eigentrack/bvh.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

struct Standing {
    BvhReader reader;
    ParameterLayout layout;
    BodyShape shape;
    Camera camera;
    Pose pose;
    double floor = 0;
    double height = 0;
};

// The clip's first frame (standing on the floor), a camera 4 m in front of
// it turned 30° about the vertical, so that depth has both floor axes.
void stand(const std::string &path, Standing &s)
{
    ASSERT_TRUE(s.reader.open(path.c_str()).isOk()) << path;
    const Skeleton &skeleton = s.reader.skeleton();
    std::vector<double> frame(skeleton.channelCount());
    ASSERT_TRUE(s.reader.readFrame(frame.data()).isOk());
    auto layout = ParameterLayout::create(skeleton);
    ASSERT_TRUE(layout.isOk()) << layout.status().message();
    s.layout = *layout;
    s.shape = defaultShape(skeleton);
    poseFromChannels(skeleton, frame.data(), s.pose);
    s.height = estimateBodyHeight(skeleton);
    WorldPose world;
    forwardKinematics(skeleton, s.pose, world);
    Eigen::Vector3d ends[2 * kMaxCapsules];
    double bottoms[2 * kMaxCapsules];
    const int lowest = placeEndSpheres(s.shape, world, ends, bottoms);
    ASSERT_GE(lowest, 0);
    s.floor = bottoms[lowest];
    const double yaw = 30 * M_PI / 180;
    // World → camera: y down, looking along the world's −z turned by yaw.
    Eigen::Matrix3d R;
    R << std::cos(yaw), 0, -std::sin(yaw), 0, -1, 0, -std::sin(yaw), 0, -std::cos(yaw);
    s.camera.R = R;
    s.camera.t = -R * (world.joint[s.layout.rootJoint()].t + Eigen::Vector3d(0, 0, 2.4 * s.height));
    s.camera.fx = s.camera.fy = 300;
    s.camera.width = 320;
    s.camera.height = 240;
}

bool measure(const Standing &s, const Pose &pose, double contact, Balance &b, WorldPose &world,
             Eigen::Vector3d *ends)
{
    forwardKinematics(s.reader.skeleton(), pose, world);
    double bottoms[2 * kMaxCapsules];
    placeEndSpheres(s.shape, world, ends, bottoms);
    return measureBalance(s.shape, world, s.camera, ends, bottoms, s.floor, contact, b);
}

// The first frame's balance, measured with a 2 % contact band, and its gradient.
struct Measured {
    Standing s;
    double contact = 0;
    Balance balance;
    WorldPose world;
    Eigen::Vector3d ends[2 * kMaxCapsules];
    PoseVector g;
};

void measureStanding(const std::string &path, Measured &m)
{
    ASSERT_NO_FATAL_FAILURE(stand(test::dataPath(path), m.s));
    m.contact = 0.02 * m.s.height;
    ASSERT_TRUE(measure(m.s, m.s.pose, m.contact, m.balance, m.world, m.ends));
    balanceGradient(m.s.reader.skeleton(), m.s.layout, m.s.shape, m.world, m.ends, m.balance, m.g);
}

}  // namespace

class BalanceGradient : public ::testing::TestWithParam<const char *> {};

// Against central differences of the offset, for poses around the first
// frame. With the contact band above the whole body every end sphere
// carries full weight, so the weights the gradient holds do not change.
TEST_P(BalanceGradient, MatchesFiniteDifferencesOfTheOffset)
{
    Standing s;
    ASSERT_NO_FATAL_FAILURE(stand(test::dataPath(GetParam()), s));
    const Skeleton &skeleton = s.reader.skeleton();
    const double contact = 10 * s.height;
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0, 0.2);
    const double h = 1e-6;
    double worst = 0, largest = 0;
    for (int trial = 0; trial < 4; ++trial) {
        Pose pose = s.pose;
        PoseVector jitter(s.layout.count());
        for (int p = 0; p < s.layout.count(); ++p) jitter[p] = n(rng);
        applyIncrement(s.layout, jitter, pose);
        Balance b;
        WorldPose world;
        Eigen::Vector3d ends[2 * kMaxCapsules];
        ASSERT_TRUE(measure(s, pose, contact, b, world, ends));
        PoseVector g;
        balanceGradient(skeleton, s.layout, s.shape, world, ends, b, g);
        ASSERT_EQ(g.size(), s.layout.count());
        for (int k = 0; k < s.layout.count(); ++k) {
            PoseVector e = PoseVector::Zero(s.layout.count());
            e[k] = h;
            Pose plus = pose, minus = pose;
            applyIncrement(s.layout, e, plus);
            applyIncrement(s.layout, -e, minus);
            Balance bp, bm;
            WorldPose wp, wm;
            Eigen::Vector3d ep[2 * kMaxCapsules], em[2 * kMaxCapsules];
            ASSERT_TRUE(measure(s, plus, contact, bp, wp, ep));
            ASSERT_TRUE(measure(s, minus, contact, bm, wm, em));
            const double fd = (bp.offset - bm.offset) / (2 * h);
            worst = std::max(worst, std::fabs(fd - g[k]));
            largest = std::max(largest, std::fabs(fd));
        }
    }
    EXPECT_GT(largest, 0.01 * s.height);  // the offset does depend on the joints
    EXPECT_LT(worst, 1e-5 * std::max(1.0, largest)) << GetParam() << " largest derivative " << largest;
}

INSTANTIATE_TEST_SUITE_P(BothSkeletons, BalanceGradient,
                         ::testing::Values("cmu/131_01.bvh", "bandai/dataset-1_walk_normal_001.bvh"));

TEST(Balance, MovingTheWholeBodyLeavesTheOffsetAndItsTranslationColumnsZero)
{
    Measured m;
    ASSERT_NO_FATAL_FAILURE(measureStanding("bandai/dataset-1_walk_normal_001.bvh", m));
    const int to = m.s.layout.translationOffset();
    ASSERT_GE(to, 0);
    EXPECT_LT(m.g.segment<3>(to).norm(), 1e-9);
    // Sideways along the floor: the feet go too, nothing changes.
    Pose moved = m.s.pose;
    moved.translation[m.s.layout.rootJoint()] += Eigen::Vector3d(0.3, 0, -0.2) * m.s.height;
    Balance after;
    ASSERT_TRUE(measure(m.s, moved, m.contact, after, m.world, m.ends));
    EXPECT_NEAR(after.offset, m.balance.offset, 1e-9 * m.s.height);
    // Standing, the centre is over the feet: within a foot's length.
    EXPECT_LT(std::fabs(m.balance.offset), 0.15 * m.s.height);
}

TEST(Balance, LeaningTowardsTheCameraMovesTheCentreNearer)
{
    Measured m;
    ASSERT_NO_FATAL_FAILURE(measureStanding("cmu/131_01.bvh", m));
    // A step along −g brings the centre nearer the camera (a smaller depth
    // offset). Linearly by step·|g|; less, as feet that tilt off the floor
    // fade out of the support (the weights the gradient holds).
    const double step = 0.02, slope = m.g.norm();
    Pose lean = m.s.pose;
    applyIncrement(m.s.layout, PoseVector(-step * m.g / slope), lean);
    Balance leaning;
    ASSERT_TRUE(measure(m.s, lean, m.contact, leaning, m.world, m.ends));
    EXPECT_LT(leaning.offset - m.balance.offset, -0.5 * step * slope);
    EXPECT_GT(leaning.offset - m.balance.offset, -1.2 * step * slope);
}

TEST(Balance, ABodyOffTheFloorOrACameraLookingStraightDownMeasuresNothing)
{
    Standing s;
    ASSERT_NO_FATAL_FAILURE(stand(test::dataPath("bandai/dataset-1_walk_normal_001.bvh"), s));
    const double contact = 0.02 * s.height;
    Balance b;
    WorldPose world;
    Eigen::Vector3d ends[2 * kMaxCapsules];
    Pose jumped = s.pose;
    jumped.translation[s.layout.rootJoint()].y() += 0.1 * s.height;  // 4 contact bands up
    EXPECT_FALSE(measure(s, jumped, contact, b, world, ends));
    EXPECT_EQ(b.supportWeight, 0.0);
    Standing down;
    ASSERT_NO_FATAL_FAILURE(stand(test::dataPath("bandai/dataset-1_walk_normal_001.bvh"), down));
    down.camera.R << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // optical axis along the world's −y
    EXPECT_FALSE(measure(down, down.pose, contact, b, world, ends));
    EXPECT_TRUE(measure(s, s.pose, contact, b, world, ends));
    EXPECT_FALSE(measure(s, s.pose, 0.0, b, world, ends));  // no contact band
}
