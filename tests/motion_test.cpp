#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "eigentrack/host/motion.hpp"
#include "eigentrack/pose.hpp"
#include "skeleton_builder.hpp"
#include "test_data.hpp"

using namespace eigentrack;
using host::Motion;

namespace {

const Motion &cmu()
{
    static const Motion motion = host::loadMotion(test::dataPath("cmu/131_01.bvh"));
    return motion;
}

const Motion &bandai()
{
    static const Motion motion = host::loadMotion(test::dataPath("bandai/dataset-1_walk_normal_001.bvh"));
    return motion;
}

int rotationChannels(const Joint &joint)
{
    int n = 0;
    for (int c = 0; c < joint.channelCount; ++c) n += isRotation(joint.channels[c]);
    return n;
}

TEST(Motion, LoadsFramesAndNominalRate)
{
    EXPECT_EQ(cmu().frameCount(), 994);
    EXPECT_EQ(cmu().frames[0].size(), 96u);
    EXPECT_EQ(cmu().frames[0][0], 5.23);
    EXPECT_EQ(cmu().frameTime, 0.0083333);
    EXPECT_EQ(cmu().fps(), 120.0);  // 1 / .0083333 = 120.0005
    EXPECT_EQ(bandai().frameCount(), 195);
    EXPECT_EQ(bandai().fps(), 30.0);

    Motion odd;
    odd.frameTime = 1.0 / 23.976;
    EXPECT_DOUBLE_EQ(odd.fps(), 23.976);  // not near a whole number: unchanged
}

TEST(Motion, LoadThrowsTheCoreMessage)
{
    const std::string dir = test::makeTempDir("motion");
    const std::string path = test::writeFile(dir + "/bad.bvh", "HIERARCHY\nROOT Hips\nOFFSET 0 0 0\n");
    try {
        host::loadMotion(path);
        FAIL() << "no exception";
    } catch (const std::runtime_error &e) {
        EXPECT_EQ(std::string(e.what()), path + ":3:1: expected '{' after ROOT name, got 'OFFSET'");
    }
}

TEST(Motion, SaveAndLoadRoundTrip)
{
    const std::string path = test::makeTempDir("motion") + "/copy.bvh";
    host::saveMotion(path, bandai());
    const Motion copy = host::loadMotion(path);
    EXPECT_EQ(copy.frameTime, bandai().frameTime);
    EXPECT_EQ(copy.skeleton.jointCount(), bandai().skeleton.jointCount());
    EXPECT_EQ(copy.frames, bandai().frames);

    Motion broken = bandai();
    broken.frames[7].pop_back();
    EXPECT_THROW(host::saveMotion(path, broken), std::runtime_error);
}

TEST(Motion, DownsamplingByAWholeFactorKeepsEveryNthFrame)
{
    const Motion resampled = host::resampleMotion(cmu(), 30.0);
    EXPECT_DOUBLE_EQ(resampled.frameTime, 1.0 / 30.0);
    EXPECT_EQ(resampled.fps(), 30.0);
    ASSERT_EQ(resampled.frameCount(), 993 / 4 + 1);
    for (int k = 0; k < resampled.frameCount(); ++k)
        for (std::size_t c = 0; c < 96; ++c)
            ASSERT_NEAR(resampled.frames[k][c], cmu().frames[4 * k][c], 1e-6) << "frame " << k << " channel " << c;
}

// Checks that resampled frame `at` lies halfway between source frames k, k+1.
void expectMidway(const Motion &source, int k, const std::vector<double> &halfway)
{
    const Skeleton &skeleton = source.skeleton;
    const std::vector<double> &fa = source.frames[k];
    const std::vector<double> &fb = source.frames[k + 1];
    Pose a, b, mid;
    poseFromChannels(skeleton, fa.data(), a);
    poseFromChannels(skeleton, fb.data(), b);
    poseFromChannels(skeleton, halfway.data(), mid);
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const Joint &joint = skeleton.joint(j);
        // Positions halfway, rotations halfway along the shortest arc.
        ASSERT_LT((mid.translation[j] - 0.5 * (a.translation[j] + b.translation[j])).norm(), 1e-9) << joint.name;
        const double whole = a.rotation[j].angularDistance(b.rotation[j]);
        ASSERT_NEAR(a.rotation[j].angularDistance(mid.rotation[j]), whole / 2, 1e-9) << joint.name << " " << k;
        ASSERT_NEAR(mid.rotation[j].angularDistance(b.rotation[j]), whole / 2, 1e-9) << joint.name << " " << k;
        // Euler angles stay on the source's branch: no 360° jumps. (Only
        // where the source moves smoothly: CMU's thumbs jump by > 90°.)
        if (whole > 0.5) continue;
        for (int c = 0; c < joint.channelCount; ++c) {
            const std::size_t u = static_cast<std::size_t>(joint.firstChannel + c);
            if (!isRotation(joint.channels[c])) continue;
            const double low = std::min(fa[u], fb[u]) - 90.0;
            const double high = std::max(fa[u], fb[u]) + 90.0;
            ASSERT_TRUE(halfway[u] > low && halfway[u] < high) << joint.name << " frame " << k << ": " << halfway[u];
        }
    }
}

TEST(Motion, UpsamplingInterpolatesMidway)
{
    const Motion &source = bandai();
    const Motion resampled = host::resampleMotion(source, 60.0);
    ASSERT_EQ(resampled.frameCount(), 2 * (source.frameCount() - 1) + 1);
    for (int k = 0; k + 1 < source.frameCount(); ++k) {
        for (std::size_t c = 0; c < source.frames[k].size(); ++c)
            ASSERT_NEAR(resampled.frames[2 * k][c], source.frames[k][c], 1e-6);
        expectMidway(source, k, resampled.frames[2 * k + 1]);
    }
}

TEST(Motion, ResamplingBetweenFramesOfMixedEulerOrders)
{
    // 120 → 48 fps: every other output frame falls halfway between two
    // CMU frames, whose legs turn Z-Y-X and arms Z-X-Y.
    const Motion &source = cmu();
    const Motion resampled = host::resampleMotion(source, 48.0);
    ASSERT_EQ(resampled.frameCount(), static_cast<int>(993 / 2.5) + 1);
    for (int k = 1; k < resampled.frameCount(); k += 2) expectMidway(source, (5 * k) / 2, resampled.frames[k]);
}

TEST(Motion, ResamplingInterpolatesAnglesOfJointsWithFewRotationChannels)
{
    Motion motion;
    ASSERT_TRUE(motion.skeleton.addJoint(
        test::joint("Root", -1, {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation})));
    ASSERT_TRUE(motion.skeleton.addJoint(test::joint("Knee", 0, {Channel::Xrotation})));
    motion.frameTime = 1.0 / 10.0;
    motion.frames = {{0, 0, 0, 10}, {90, 0, 0, 30}};
    const Motion resampled = host::resampleMotion(motion, 20.0);
    ASSERT_EQ(resampled.frameCount(), 3);
    EXPECT_NEAR(resampled.frames[1][0], 45.0, 1e-9);
    EXPECT_NEAR(resampled.frames[1][1], 0.0, 1e-9);
    EXPECT_NEAR(resampled.frames[1][3], 20.0, 1e-9);
    EXPECT_EQ(resampled.frames[2], motion.frames[1]);
    EXPECT_EQ(rotationChannels(motion.skeleton.joint(1)), 1);
}

TEST(Motion, ResampleRejectsANonPositiveRate)
{
    EXPECT_THROW(host::resampleMotion(bandai(), 0.0), std::invalid_argument);
    EXPECT_THROW(host::resampleMotion(bandai(), NAN), std::invalid_argument);
    Motion empty;
    empty.skeleton = bandai().skeleton;
    EXPECT_EQ(host::resampleMotion(empty, 60.0).frameCount(), 0);
}

TEST(Motion, ListsBvhFilesRecursivelyAndSorted)
{
    const std::string dir = test::makeTempDir("motion-list");
    std::filesystem::create_directories(dir + "/b/deeper");
    test::writeFile(dir + "/z.bvh", "");
    test::writeFile(dir + "/a.BVH", "");
    test::writeFile(dir + "/b/deeper/c.bvh", "");
    test::writeFile(dir + "/b/notes.txt", "");
    EXPECT_EQ(host::listBvhFiles(dir),
              (std::vector<std::string>{dir + "/a.BVH", dir + "/b/deeper/c.bvh", dir + "/z.bvh"}));
    EXPECT_EQ(host::listBvhFiles(dir + "/b/notes.txt"), std::vector<std::string>{dir + "/b/notes.txt"});
    EXPECT_THROW(host::listBvhFiles(dir + "/missing"), std::runtime_error);
}

}  // namespace
