// `eigentrack complete` on the host (posture_data.hpp completeMotion): the
// hidden joints' input values must not influence the result.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "eigentrack/host/posture_data.hpp"
#include "test_data.hpp"
#include "thrown_message.hpp"

namespace eigentrack {
namespace {

using test::errorOf;

const char kCmuStill[] = "LHipJoint,RHipJoint,LeftCollar,RightCollar,lhand,rhand";

const EigenBasis &cmuBasis()
{
    static const std::unique_ptr<EigenBasis> basis = [] {
        host::TrainingOptions options;
        options.rate = 30.0;
        options.fixedJoints = kCmuStill;
        const std::unique_ptr<host::PostureShard> shard = host::accumulatePostureData(
            {test::dataPath("cmu/131_02.bvh"), test::dataPath("cmu/131_03.bvh")}, options);
        auto built = std::make_unique<EigenBasis>();
        host::buildBasis(*shard, BasisOptions{}, "complete_tool_test", *built);
        return built;
    }();
    return *basis;
}

const host::Motion &testMotion()
{
    static const host::Motion motion = host::resampleMotion(host::loadMotion(test::dataPath("cmu/131_01.bvh")), 30.0);
    return motion;
}

const std::vector<host::HiddenSpan> &spans()
{
    static const std::vector<host::HiddenSpan> s = {host::parseHiddenSpan("LeftShoulder,LeftElbow,LeftWrist@30-89"),
                                                    host::parseHiddenSpan("RightHip,RightKnee,RightAnkle@60-130")};
    return s;
}

CompletionOptions method(CompletionMethod m, bool adaptive = false)
{
    CompletionOptions options;
    options.method = m;
    options.adaptive = adaptive;
    return options;
}

// Every channel of the joints `names` over frames first..last replaced by nonsense.
host::Motion scrambled(const host::Motion &motion, const std::vector<std::string> &names, int first, int last,
                       double value)
{
    host::Motion out = motion;
    for (const std::string &name : names) {
        const Joint &joint = motion.skeleton.joint(motion.skeleton.find(name.c_str()));
        for (int f = first; f <= last; ++f)
            for (int c = 0; c < joint.channelCount; ++c)
                out.frames[static_cast<std::size_t>(f)][static_cast<std::size_t>(joint.firstChannel + c)] =
                    value * (c + 1) + f;
    }
    return out;
}

TEST(CompleteTool, HiddenValuesDoNotInfluenceTheResult)
{
    const host::Motion &motion = testMotion();
    host::Motion garbage = scrambled(motion, {"LeftShoulder", "LeftElbow", "LeftWrist"}, 30, 89, 123.0);
    garbage = scrambled(garbage, {"RightHip", "RightKnee", "RightAnkle"}, 60, 130, -1e6);
    for (const CompletionOptions &options :
         {method(CompletionMethod::Temporal), method(CompletionMethod::Temporal, true),
          method(CompletionMethod::Regularised), method(CompletionMethod::Regularised, true),
          method(CompletionMethod::Paper), method(CompletionMethod::LeastSquares), method(CompletionMethod::Mean)}) {
        host::MotionCompletionSummary summary;
        const host::Motion a = host::completeMotion(motion, "131_01", cmuBasis(), spans(), options, &summary);
        const host::Motion b = host::completeMotion(garbage, "garbage", cmuBasis(), spans(), options);
        ASSERT_EQ(a.frameCount(), motion.frameCount());
        for (int f = 0; f < motion.frameCount(); ++f)
            ASSERT_EQ(a.frames[static_cast<std::size_t>(f)], b.frames[static_cast<std::size_t>(f)])
                << completionMethodName(options.method) << (options.adaptive ? " adaptive" : "") << " frame " << f;
        EXPECT_EQ(summary.completedFrames, 101);  // 30..130
        EXPECT_EQ(summary.completedParameters, 30 * 9 + 30 * 18 + 41 * 9);  // left, both, right
    }
}

TEST(CompleteTool, OnlyTheHiddenJointsChannelsChange)
{
    const host::Motion &motion = testMotion();
    const host::Motion out = host::completeMotion(motion, "131_01", cmuBasis(), spans(), CompletionOptions{});
    const Skeleton &s = motion.skeleton;
    const Joint &elbow = s.joint(s.find("LeftElbow"));
    const Joint &knee = s.joint(s.find("RightKnee"));
    bool elbowChanged = false;
    for (int f = 0; f < motion.frameCount(); ++f) {
        const auto &in = motion.frames[static_cast<std::size_t>(f)];
        const auto &done = out.frames[static_cast<std::size_t>(f)];
        for (int j = 0; j < s.jointCount(); ++j) {
            const Joint &joint = s.joint(j);
            const std::string name = joint.name;
            const bool left = name == "LeftShoulder" || name == "LeftElbow" || name == "LeftWrist";
            const bool right = name == "RightHip" || name == "RightKnee" || name == "RightAnkle";
            const bool hidden = (left && f >= 30 && f <= 89) || (right && f >= 60 && f <= 130);
            for (int c = 0; c < joint.channelCount; ++c) {
                const std::size_t i = static_cast<std::size_t>(joint.firstChannel + c);
                if (!hidden) ASSERT_EQ(done[i], in[i]) << name << " frame " << f;
                else if (&joint == &elbow) elbowChanged = elbowChanged || done[i] != in[i];
            }
        }
        for (int c = 0; c < knee.channelCount; ++c) ASSERT_TRUE(std::isfinite(done[static_cast<std::size_t>(knee.firstChannel + c)]));
    }
    EXPECT_TRUE(elbowChanged);
}

TEST(CompleteTool, MistakesAreNamed)
{
    const host::Motion &motion = testMotion();
    EXPECT_EQ(errorOf([&] {
                  host::completeMotion(motion, "131_01", cmuBasis(), {host::parseHiddenSpan("LFingers@3-4")},
                                       CompletionOptions{});
              }),
              "131_01: --hide LFingers: joint 'LFingers' is not a posture joint (fixed, or the root)");
    EXPECT_EQ(errorOf([&] {
                  host::completeMotion(motion, "131_01", cmuBasis(), {host::parseHiddenSpan("Head@200-249")},
                                       CompletionOptions{});
              }),
              "131_01: --hide Head@200-249 reaches past the last frame (248)");
    const host::Motion fast = host::loadMotion(test::dataPath("cmu/131_01.bvh"));
    EXPECT_EQ(errorOf([&] {
                  host::completeMotion(fast, "131_01.bvh", cmuBasis(), {host::parseHiddenSpan("Head@3-4")},
                                       CompletionOptions{});
              }),
              "131_01.bvh: is at 120 frames/s, but the basis' dynamics are at 30 frames/s (give --rate 30, or a "
              "per-frame method)");
    // A per-frame method does not care about the rate.
    EXPECT_EQ(errorOf([&] {
                  host::completeMotion(fast, "131_01.bvh", cmuBasis(), {host::parseHiddenSpan("Head@3-4")},
                                       method(CompletionMethod::Regularised));
              }),
              "no error");
}

TEST(CompleteTool, HideSpecifications)
{
    const host::HiddenSpan span = host::parseHiddenSpan("LeftElbow,LeftWrist@5-9");
    EXPECT_EQ(span.joints, "LeftElbow,LeftWrist");
    EXPECT_EQ(span.first, 5);
    EXPECT_EQ(span.last, 9);
    const host::HiddenSpan one = host::parseHiddenSpan("Head@7");
    EXPECT_EQ(one.first, 7);
    EXPECT_EQ(one.last, 7);
    EXPECT_EQ(errorOf([] { host::parseHiddenSpan("Head@9-5"); }), "--hide 'Head@9-5': the range ends before it starts");
    EXPECT_EQ(errorOf([] { host::parseHiddenSpan("Head"); }),
              "--hide expects J1,J2@A-B (joints, then frames A..B from 0), got 'Head'");
    EXPECT_EQ(errorOf([] { host::parseHiddenSpan("Head@x-3"); }),
              "--hide expects J1,J2@A-B (joints, then frames A..B from 0), got 'Head@x-3'");
    EXPECT_EQ(errorOf([] { host::parseHiddenSpan("Head,,Neck@1-2"); }), "--hide 'Head,,Neck@1-2' has an empty joint name");
}

}  // namespace
}  // namespace eigentrack
