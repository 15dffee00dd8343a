#include "eigentrack/host/evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "eigentrack/kinematics.hpp"
#include "eigentrack/pose.hpp"
#include "test_data.hpp"

namespace eigentrack {
namespace {

using host::Evaluation;
using host::EvaluationOptions;
using host::Motion;

constexpr double kPi = 3.14159265358979323846;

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

EvaluationOptions withScale(double mmPerUnit)
{
    EvaluationOptions options;
    options.mmPerUnit = mmPerUnit;
    return options;
}

int channelIndex(const Skeleton &skeleton, const char *joint, Channel channel)
{
    const int j = skeleton.find(joint);
    const Joint &info = skeleton.joint(j);
    for (int c = 0; c < info.channelCount; ++c)
        if (info.channels[c] == channel) return info.firstChannel + c;
    ADD_FAILURE() << joint << " has no channel " << channelName(channel);
    return -1;
}

Motion withChannelShifted(const Motion &motion, int channel, double shift)
{
    Motion shifted = motion;
    for (auto &frame : shifted.frames) frame[channel] += shift;
    return shifted;
}

int pointIndex(const Evaluation &e, const std::string &name)
{
    for (std::size_t i = 0; i < e.points.size(); ++i)
        if (e.points[i].name == name) return static_cast<int>(i);
    return -1;
}

int angleIndex(const Evaluation &e, const std::string &name)
{
    for (std::size_t i = 0; i < e.angleJoints.size(); ++i)
        if (e.angleJoints[i].name == name) return static_cast<int>(i);
    return -1;
}

std::string errorOf(const Motion &truth, const Motion &tracked, const EvaluationOptions &options)
{
    try {
        host::evaluate(truth, tracked, options);
    } catch (const std::runtime_error &e) {
        return e.what();
    }
    return "no error";
}

TEST(Evaluation, IdenticalMotionsHaveZeroError)
{
    for (const Motion *motion : {&cmu(), &bandai()}) {
        const Evaluation e = host::evaluate(*motion, *motion, withScale(10.0));
        ASSERT_EQ(e.frames.size(), motion->frames.size());
        for (const host::FrameErrors &f : e.frames) {
            for (double v : f.positionMm) EXPECT_EQ(v, 0.0);
            for (double v : f.globalAngleDeg) EXPECT_NEAR(v, 0.0, 1e-9);
            for (double v : f.localAngleDeg) EXPECT_NEAR(v, 0.0, 1e-9);
        }
        EXPECT_EQ(e.mpjpeMm.max, 0.0);
        EXPECT_NEAR(e.globalAngleDeg.max, 0.0, 1e-9);
        EXPECT_FALSE(e.lengthMismatch);
    }
}

TEST(Evaluation, DefaultPointsSkipConnectorsExtraRootAndZeroEndSites)
{
    const std::vector<host::ScoredPoint> c = host::defaultScoredPoints(cmu().skeleton);
    ASSERT_FALSE(c.empty());
    EXPECT_EQ(c.front().name, "Hips");  // the root is kept although its OFFSET is zero
    auto has = [](const std::vector<host::ScoredPoint> &points, const std::string &name) {
        for (const auto &p : points)
            if (p.name == name) return true;
        return false;
    };
    EXPECT_FALSE(has(c, "LHipJoint"));  // OFFSET 0 0 0: coincides with Hips
    EXPECT_FALSE(has(c, "RHipJoint"));
    EXPECT_TRUE(has(c, "LeftHip"));
    EXPECT_TRUE(has(c, "LeftToe_end"));
    EXPECT_TRUE(has(c, "Head_end"));

    const std::vector<host::ScoredPoint> b = host::defaultScoredPoints(bandai().skeleton);
    ASSERT_FALSE(b.empty());
    EXPECT_EQ(b.front().name, "Hips");   // joint_Root, the extra root at the floor, is left out
    EXPECT_FALSE(has(b, "joint_Root"));
    EXPECT_FALSE(has(b, "Head_end"));    // Bandai's End Sites are all "OFFSET 0 0 0"
    EXPECT_EQ(b.size(), 21u);            // 22 joints minus joint_Root
}

TEST(Evaluation, RootTranslationMovesEveryPointByTheOffset)
{
    const double d = 2.5, mmPerUnit = 17.0;
    struct Case {
        const Motion *motion;
        const char *root;
    };
    for (const Case &c : {Case{&cmu(), "Hips"}, Case{&bandai(), "Hips"}}) {
        const int channel = channelIndex(c.motion->skeleton, c.root, Channel::Xposition);
        const Motion moved = withChannelShifted(*c.motion, channel, d);
        const Evaluation e = host::evaluate(*c.motion, moved, withScale(mmPerUnit));
        for (const host::FrameErrors &f : e.frames) {
            for (double v : f.positionMm) ASSERT_NEAR(v, d * mmPerUnit, 1e-9);
            for (double v : f.rootAlignedMm) ASSERT_NEAR(v, 0.0, 1e-9);
            for (double v : f.globalAngleDeg) ASSERT_NEAR(v, 0.0, 1e-9);
        }
        EXPECT_NEAR(e.mpjpeMm.mean, d * mmPerUnit, 1e-9);
        EXPECT_NEAR(e.mpjpeMm.p95, d * mmPerUnit, 1e-9);
        EXPECT_NEAR(e.rootAlignedMpjpeMm.max, 0.0, 1e-9);
    }
}

TEST(Evaluation, RotatingOneJointByTenDegrees)
{
    // Zrotation Yrotation Xrotation: R = Rz·Ry·Rx, so adding 10° to the X
    // channel turns the knee by Rx(10°) about its own (rotated) x axis.
    const Motion &truth = cmu();
    const Skeleton &skeleton = truth.skeleton;
    const Motion tracked = withChannelShifted(truth, channelIndex(skeleton, "LeftKnee", Channel::Xrotation), 10.0);
    const double mmPerUnit = 10.0;
    EvaluationOptions options = withScale(mmPerUnit);
    options.lastFrame = 99;
    const Evaluation e = host::evaluate(truth, tracked, options);
    ASSERT_EQ(e.frames.size(), 100u);

    const int knee = skeleton.find("LeftKnee");
    const double chordPerUnitRadius = 2.0 * std::sin(5.0 * kPi / 180.0);
    // The ankle's OFFSET (2.36770, -6.50520, 0) lies 6.50520 units from the knee's x axis.
    const double ankleChordMm = chordPerUnitRadius * 6.50520 * mmPerUnit;

    Pose pose;
    WorldPose world;
    for (const host::FrameErrors &f : e.frames) {
        poseFromChannels(skeleton, truth.frames[f.frame].data(), pose);
        forwardKinematics(skeleton, pose, world);
        for (std::size_t i = 0; i < e.angleJoints.size(); ++i) {
            const int j = e.angleJoints[i].joint;
            const bool below = skeleton.isAncestorOrSelf(knee, j);
            ASSERT_NEAR(f.globalAngleDeg[i], below ? 10.0 : 0.0, 1e-9) << e.angleJoints[i].name;
            ASSERT_NEAR(f.localAngleDeg[i], j == knee ? 10.0 : 0.0, 1e-9) << e.angleJoints[i].name;
        }
        for (std::size_t i = 0; i < e.points.size(); ++i) {
            const host::ScoredPoint &p = e.points[i];
            double expected = 0;
            if (p.joint != knee && skeleton.isAncestorOrSelf(knee, p.joint)) {
                // Distance from the knee's x axis, in the knee's frame.
                const Eigen::Vector3d at = p.endSite ? world.joint[p.joint].apply(skeleton.joint(p.joint).endSite)
                                                     : world.joint[p.joint].t;
                const Eigen::Vector3d local = world.joint[knee].applyInverse(at);
                expected = chordPerUnitRadius * std::hypot(local.y(), local.z()) * mmPerUnit;
            }
            ASSERT_NEAR(f.positionMm[i], expected, 1e-9) << p.name << " frame " << f.frame;
            // The root does not move, so aligning it changes nothing.
            ASSERT_NEAR(f.rootAlignedMm[i], expected, 1e-9) << p.name << " frame " << f.frame;
        }
        ASSERT_NEAR(f.positionMm[pointIndex(e, "LeftAnkle")], ankleChordMm, 1e-9);
    }
    EXPECT_NEAR(e.jointMeanLocalDeg[angleIndex(e, "LeftKnee")], 10.0, 1e-9);
    EXPECT_NEAR(e.jointMeanLocalDeg[angleIndex(e, "LeftAnkle")], 0.0, 1e-9);
    EXPECT_NEAR(e.jointMeanGlobalDeg[angleIndex(e, "LeftAnkle")], 10.0, 1e-9);
    EXPECT_EQ(e.points[host::worstPoints(e, 1).front()].name, "LeftToe_end");
}

TEST(Evaluation, PercentilesInterpolateBetweenClosestRanks)
{
    const std::vector<double> values{3, 1, 4, 1, 5, 9, 2, 6};  // sorted: 1 1 2 3 4 5 6 9
    EXPECT_DOUBLE_EQ(host::percentile(values, 0), 1.0);
    EXPECT_DOUBLE_EQ(host::percentile(values, 25), 1.75);  // position 1.75
    EXPECT_DOUBLE_EQ(host::percentile(values, 50), 3.5);   // position 3.5
    EXPECT_DOUBLE_EQ(host::percentile(values, 95), 7.95);  // position 6.65: 6 + 0.65·3
    EXPECT_DOUBLE_EQ(host::percentile(values, 100), 9.0);
    const host::ErrorStatistics s = host::summarise(values);
    EXPECT_DOUBLE_EQ(s.mean, 31.0 / 8.0);
    EXPECT_DOUBLE_EQ(s.median, 3.5);
    EXPECT_DOUBLE_EQ(s.p95, 7.95);
    EXPECT_DOUBLE_EQ(s.max, 9.0);
    EXPECT_DOUBLE_EQ(host::percentile({7.0}, 95), 7.0);
    EXPECT_THROW(host::percentile({}, 50), std::invalid_argument);
}

TEST(Evaluation, MismatchedSkeletonsAreAnError)
{
    EXPECT_EQ(errorOf(cmu(), bandai(), withScale(10)),
              "skeletons differ: the truth has 31 joints, the tracked motion 22");
    Motion renamed = cmu();
    std::strcpy(renamed.skeleton.joint(5).name, "Foot");
    EXPECT_EQ(errorOf(cmu(), renamed, withScale(10)),
              "skeletons differ at joint 5: 'LeftToe' in the truth, 'Foot' in the tracked motion");
}

TEST(Evaluation, FrameCountMismatchIsAnErrorUnlessAllowed)
{
    Motion shorter = cmu();
    shorter.frames.pop_back();
    EXPECT_EQ(errorOf(cmu(), shorter, withScale(10)),
              "frame counts differ: the truth has 994 frames, the tracked motion 993");
    EvaluationOptions options = withScale(10);
    options.allowLengthMismatch = true;
    const Evaluation e = host::evaluate(cmu(), shorter, options);
    EXPECT_TRUE(e.lengthMismatch);
    EXPECT_EQ(e.frames.size(), 993u);
    EXPECT_EQ(e.frames.back().frame, 992);
}

TEST(Evaluation, JointSubsetExclusionsAndFrameRange)
{
    EvaluationOptions options = withScale(10);
    options.joints = {"LeftKnee", "LeftToe_end", "LHipJoint"};
    options.exclude = {"LHipJoint"};
    options.firstFrame = 10;
    options.lastFrame = 19;
    const Evaluation e = host::evaluate(cmu(), cmu(), options);
    ASSERT_EQ(e.points.size(), 2u);
    EXPECT_EQ(e.points[0].name, "LeftKnee");
    EXPECT_EQ(e.points[1].name, "LeftToe_end");
    EXPECT_TRUE(e.points[1].endSite);
    ASSERT_EQ(e.angleJoints.size(), 1u);  // End Sites have no rotation
    ASSERT_EQ(e.frames.size(), 10u);
    EXPECT_EQ(e.frames.front().frame, 10);
    EXPECT_DOUBLE_EQ(e.frames.front().time, 10 * cmu().frameTime);

    options.exclude = {"Nope"};
    EXPECT_EQ(errorOf(cmu(), cmu(), options), "unknown joint 'Nope' (joint names, or <joint>_end for an End Site)");
    options.exclude.clear();
    options.lastFrame = 994;
    EXPECT_EQ(errorOf(cmu(), cmu(), options), "frame range 10-994 is outside frames 0-993");
    options.lastFrame = -1;
    options.mmPerUnit = 0;
    EXPECT_EQ(errorOf(cmu(), cmu(), options), "millimetres per unit must be a positive number, got 0.000000");
}

TEST(Evaluation, CsvAndJsonReports)
{
    EvaluationOptions options = withScale(10);
    options.joints = {"Hips", "LeftToe_end"};
    options.lastFrame = 2;
    const Motion moved = withChannelShifted(cmu(), channelIndex(cmu().skeleton, "Hips", Channel::Yposition), 1.0);
    const Evaluation e = host::evaluate(cmu(), moved, options);
    EXPECT_NEAR(e.rootAlignedMpjpeMm.max, 0.0, 1e-9);

    std::ostringstream csv;
    host::writeErrorsCsv(csv, e);
    std::istringstream lines(csv.str());
    std::string header, row;
    std::getline(lines, header);
    EXPECT_EQ(header, "frame,time,mpjpe_mm,angle_deg,local_angle_deg,Hips_mm,LeftToe_end_mm,Hips_deg,Hips_local_deg");
    std::getline(lines, row);
    EXPECT_EQ(row, "0,0.000000,10.0000,0.0000,0.0000,10.0000,10.0000,0.0000,0.0000");
    int rows = 1;
    while (std::getline(lines, row)) ++rows;
    EXPECT_EQ(rows, 3);

    std::ostringstream json;
    host::writeSummaryJson(json, e);
    EXPECT_NE(json.str().find("\"frames\": 3,"), std::string::npos);
    EXPECT_NE(json.str().find("\"mpjpe_mm\": {\"mean\": 10, \"median\": 10, \"p95\": 10, \"max\": 10}"),
              std::string::npos);
    EXPECT_NE(json.str().find("\"root_aligned_mpjpe_mm\": {\"mean\": "),
              std::string::npos);
    EXPECT_NE(json.str().find("{\"name\": \"LeftToe_end\", \"end_site\": true, \"mean_mm\": 10}"),
              std::string::npos);
}

}  // namespace
}  // namespace eigentrack
