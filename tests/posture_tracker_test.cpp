// The full loop: segments judged hidden are not solved but completed from
// the eigenbasis, and a frame that hides everything still gives a finite,
// flagged pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "eigentrack/builtin_basis.hpp"
#include "eigentrack/host/posture_data.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/posture_tracker.hpp"
#include "rendered_clip.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;

struct Loop {
    GradientTracker tracker;
    EigenBasis basis;
    PostureTracker posture;
};

class PostureTrackerTest : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        clip_ = new test::RenderedClip(test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, 40, 320, 240));
    }
    static void TearDownTestSuite()
    {
        delete clip_;
        clip_ = nullptr;
    }

    std::unique_ptr<Loop> makeLoop(bool withBasis, CompletionMethod method = CompletionMethod::Temporal,
                                   double priorWeight = 0.0, double priorRadius = 0.0, bool complete = true)
    {
        auto loop = std::make_unique<Loop>();
        const Skeleton &skeleton = clip_->motion.skeleton;
        bool fixed[kMaxJoints];
        defaultFixedJoints(skeleton, fixed);
        EXPECT_TRUE(markFixedJoints(skeleton, "LHipJoint,RHipJoint", fixed));
        Expected<ParameterLayout> layout = ParameterLayout::create(skeleton, fixed);
        EXPECT_TRUE(layout);
        EXPECT_TRUE(loop->tracker.configure(skeleton, clip_->shape, *layout, clip_->camera, TrackerConfig(), nullptr));
        if (withBasis) {
            host::TrainingOptions options;
            options.rate = 30;
            options.fixedJoints = "LHipJoint,RHipJoint";
            auto shard = host::accumulatePostureData(
                {test::dataPath("cmu/131_02.bvh"), test::dataPath("cmu/131_03.bvh")}, options);
            host::buildBasis(*shard, BasisOptions(), "test", loop->basis);
        }
        CompletionOptions completion;
        completion.method = method;
        const Status status = loop->posture.configure(loop->tracker, skeleton, withBasis ? &loop->basis : nullptr,
                                                      completion, 1.0 / 30, priorWeight, priorRadius, complete);
        EXPECT_TRUE(status) << status.message();
        return loop;
    }

    // Tracks the clip's first 12 frames uncovered and returns the final
    // posture's Mahalanobis distance from the prior's mean, in units of √m.
    static double distanceAfterTracking(Loop &loop, const PosturePrior &prior)
    {
        EXPECT_TRUE(loop.posture.initialize(clip_->frame(0), clip_->truth(0)));
        PostureFrame out;
        for (int i = 1; i < 12; ++i) EXPECT_TRUE(loop.posture.track(clip_->frame(i), out));
        PostureVector x;
        prior.layout.postureFromPose(loop.posture.pose(), x);
        return prior.distance(x) / std::sqrt(double(prior.layout.size()));
    }

    static test::RenderedClip *clip_;
};

test::RenderedClip *PostureTrackerTest::clip_ = nullptr;

// The panel arrives at frame 28 of the 40 and stays for 10. By then the
// walker has moved off the ground they stood on at the start, so the
// background behind their legs is known: the cover test tells a cover from
// a misplaced body by the foreground under the mismatching points, and
// where the background was never seen (the first frames) it cannot.
constexpr int kCoverFrom = 28;

// A checkerboard panel in front of the whole person in frame i (their
// joints' image box, padded): every point of the body is covered by
// something that is not the body, and the rest of the image is unchanged.
std::vector<std::uint8_t> covered(const test::RenderedClip &clip, int i)
{
    WorldPose world;
    forwardKinematics(clip.motion.skeleton, clip.truth(i), world);
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (int j = 0; j < clip.motion.skeleton.jointCount(); ++j) {
        Eigen::Vector2d uv;
        if (!clip.camera.project(clip.camera.toCamera(world.joint[j].t), uv)) continue;
        x0 = std::min(x0, uv.x()), y0 = std::min(y0, uv.y()), x1 = std::max(x1, uv.x()), y1 = std::max(y1, uv.y());
    }
    std::vector<std::uint8_t> frame = clip.frames[i];
    const int pad = 12;
    for (int y = std::max(0, int(y0) - pad); y < std::min(clip.camera.height, int(y1) + pad); ++y)
        for (int x = std::max(0, int(x0) - pad); x < std::min(clip.camera.width, int(x1) + pad); ++x)
            frame[y * clip.camera.width + x] = ((x / 6 + y / 6) % 2) ? 230 : 20;
    return frame;
}

TEST_F(PostureTrackerTest, EverySegmentCoveredGivesAFiniteCompletedPose)
{
    auto loop = makeLoop(true);
    ASSERT_TRUE(loop->posture.initialize(clip_->frame(0), clip_->truth(0)));
    PostureFrame out;
    for (int i = 1; i < kCoverFrom; ++i) ASSERT_TRUE(loop->posture.track(clip_->frame(i), out));
    int maxCompleted = 0;
    Completion most;  // the completion of the frame that completed most joints
    for (int i = kCoverFrom; i < kCoverFrom + 10; ++i) {
        const std::vector<std::uint8_t> frame = covered(*clip_, i);
        ASSERT_TRUE(loop->posture.track(ImageView<const std::uint8_t>(frame.data(), clip_->camera.width,
                                                                      clip_->camera.height),
                                        out));
        std::printf("frame %d: %d joints completed\n", i, out.completedJoints);
        if (out.completedJoints > maxCompleted) {
            maxCompleted = out.completedJoints;
            most = out.completion;
        }

        for (int j = 0; j < clip_->motion.skeleton.jointCount(); ++j) {
            ASSERT_TRUE(loop->posture.pose().rotation[j].coeffs().allFinite()) << "frame " << i << " joint " << j;
        }
    }
    // Covered segments are judged hidden and the joints of a part hidden as
    // a whole are completed, with a posterior variance. Measured (session
    // 19): 7 of the 22 posture joints from the second covered frame on (a
    // leg and the ends of the arms; the torso's background was never seen,
    // so its mismatches cannot be told from a misplaced body and the chains
    // above stay observed: docs/tracker.md, "Known problems"). Before the
    // cover came this late, and before small capsules took their parent's
    // verdict, it was 2.
    EXPECT_GE(maxCompleted, 5);
    EXPECT_GT(most.hidden, 0);
    EXPECT_GT(most.variance, 0.0);
}

TEST_F(PostureTrackerTest, WithoutABasisHiddenJointsKeepTheirLastValue)
{
    auto loop = makeLoop(false);
    ASSERT_TRUE(loop->posture.initialize(clip_->frame(0), clip_->truth(0)));
    PostureFrame out;
    for (int i = 1; i < kCoverFrom; ++i) ASSERT_TRUE(loop->posture.track(clip_->frame(i), out));
    Pose before;
    int hiddenFrames = 0;
    bool wasHidden = false;
    const int knee = clip_->motion.skeleton.find("LeftKnee");
    for (int i = kCoverFrom; i < kCoverFrom + 10; ++i) {
        const std::vector<std::uint8_t> frame = covered(*clip_, i);
        before = loop->posture.pose();
        ASSERT_TRUE(loop->posture.track(ImageView<const std::uint8_t>(frame.data(), clip_->camera.width,
                                                                      clip_->camera.height),
                                        out));
        if (out.completed[knee] && wasHidden) {
            // Hidden on the previous frame as well: not solved, not moved.
            EXPECT_LT(before.rotation[knee].angularDistance(loop->posture.pose().rotation[knee]), 1e-4) << i;
        }
        wasHidden = out.completed[knee];
        hiddenFrames += wasHidden;
    }
    EXPECT_GE(hiddenFrames, 5);
}

TEST_F(PostureTrackerTest, UncoveredWalkingKeepsTheLegsObserved)
{
    auto loop = makeLoop(true);
    ASSERT_TRUE(loop->posture.initialize(clip_->frame(0), clip_->truth(0)));
    PostureFrame out;
    const Skeleton &s = clip_->motion.skeleton;
    int legsHidden = 0;
    for (int i = 1; i < clip_->frameCount(); ++i) {
        ASSERT_TRUE(loop->posture.track(clip_->frame(i), out));
        for (const char *name : {"LeftHip", "LeftKnee", "RightHip", "RightKnee"}) legsHidden += out.completed[s.find(name)];
    }
    // Nothing covers this person: the large segments stay observed.
    EXPECT_LE(legsHidden, 4);
}

TEST_F(PostureTrackerTest, RejectsABasisOfAnotherSkeleton)
{
    auto loop = std::make_unique<Loop>();
    host::TrainingOptions options;
    options.rate = 30;
    auto shard = host::accumulatePostureData({test::dataPath("bandai/dataset-1_bye_normal_001.bvh")}, options);
    host::buildBasis(*shard, BasisOptions(), "test", loop->basis);
    Expected<ParameterLayout> layout = ParameterLayout::create(clip_->motion.skeleton);
    ASSERT_TRUE(layout);
    ASSERT_TRUE(loop->tracker.configure(clip_->motion.skeleton, clip_->shape, *layout, clip_->camera, TrackerConfig(),
                                        nullptr));
    const Status status =
        loop->posture.configure(loop->tracker, clip_->motion.skeleton, &loop->basis, CompletionOptions(), 1.0 / 30);
    EXPECT_STREQ(status.message(), "basis does not fit this skeleton: skeleton has no joint 'Spine'");
    // A temporal basis at 30 frames/s cannot step 25 frames/s video.
    auto cmu = makeLoop(true);
    EXPECT_EQ(std::string(cmu->posture.configure(cmu->tracker, clip_->motion.skeleton, &cmu->basis,
                                                 CompletionOptions(), 1.0 / 25)
                              .message())
                  .rfind("the basis models motion at 30 frames/s", 0),
              0u);
}

TEST_F(PostureTrackerTest, ABasisJointTheTrackerKeepsFixedCountsAsObserved)
{
    auto loop = std::make_unique<Loop>();
    const Skeleton &skeleton = clip_->motion.skeleton;
    bool fixed[kMaxJoints];
    defaultFixedJoints(skeleton, fixed);
    ASSERT_TRUE(markFixedJoints(skeleton, "LHipJoint,RHipJoint,LeftWrist", fixed));
    Expected<ParameterLayout> layout = ParameterLayout::create(skeleton, fixed);
    ASSERT_TRUE(layout);
    ASSERT_TRUE(loop->tracker.configure(skeleton, clip_->shape, *layout, clip_->camera, TrackerConfig(), nullptr));
    ASSERT_TRUE(EigenBasis::fromTables(builtinBasisTables(0), loop->basis));
    ASSERT_TRUE(loop->posture.configure(loop->tracker, skeleton, &loop->basis, CompletionOptions(), 1.0 / 30));
    ASSERT_TRUE(loop->posture.initialize(clip_->frame(0), clip_->truth(0)));
    const int wrist = skeleton.find("LeftWrist");
    PostureFrame out;
    for (int i = 10; i < 20; ++i) {
        const std::vector<std::uint8_t> frame = covered(*clip_, i);
        ASSERT_TRUE(loop->posture.track(
            ImageView<const std::uint8_t>(frame.data(), clip_->camera.width, clip_->camera.height), out));
        EXPECT_FALSE(out.completed[wrist]);
        EXPECT_LT(loop->posture.pose().rotation[wrist].angularDistance(clip_->truth(0).rotation[wrist]), 1e-9);
    }
}

// The posture prior: a Gaussian pulls the tracked posture towards the basis'
// mean; with a radius it leaves a posture within that Mahalanobis distance
// alone, and beyond it pulls less than the Gaussian.
TEST_F(PostureTrackerTest, ThePosturePriorPullsOnlyBeyondItsRadius)
{
    const double weight = 10.0;
    auto none = makeLoop(true);
    auto gaussian = makeLoop(true, CompletionMethod::Temporal, weight, 0.0);
    auto far = makeLoop(true, CompletionMethod::Temporal, weight, 1e3);
    const PosturePrior &prior = gaussian->posture.prior();
    ASSERT_EQ(prior.weight, weight);
    const double free = distanceAfterTracking(*none, prior);
    // Never reached: the same pose as without the prior, to the bit.
    EXPECT_EQ(distanceAfterTracking(*far, prior), free);
    for (int j = 0; j < clip_->motion.skeleton.jointCount(); ++j)
        EXPECT_EQ(far->posture.pose().rotation[j].coeffs(), none->posture.pose().rotation[j].coeffs()) << j;
    const double pulled = distanceAfterTracking(*gaussian, prior);
    EXPECT_LT(pulled, 0.9 * free);
    // A radius half-way in pulls, but less than the Gaussian does.
    auto halfway = makeLoop(true, CompletionMethod::Temporal, weight, 0.5 * (pulled + free));
    const double partly = distanceAfterTracking(*halfway, prior);
    EXPECT_LT(partly, free);
    EXPECT_GT(partly, pulled);
}

// `eigentrack track --no-completion` with the default prior: the frozen
// baseline on the same tracker. The basis pulls the posture but completes
// nothing.
TEST_F(PostureTrackerTest, APriorWithoutCompletionHoldsHiddenJointsAndStillPulls)
{
    const double weight = 10.0;
    auto heldLoop = makeLoop(true, CompletionMethod::Temporal, weight, 0.0, false);
    EXPECT_TRUE(heldLoop->posture.hasBasis());
    EXPECT_FALSE(heldLoop->posture.completes());
    EXPECT_EQ(heldLoop->posture.prior().weight, weight);
    ASSERT_TRUE(heldLoop->posture.initialize(clip_->frame(0), clip_->truth(0)));
    PostureFrame out;
    for (int i = 1; i < kCoverFrom; ++i) ASSERT_TRUE(heldLoop->posture.track(clip_->frame(i), out));
    // Every joint hidden in two frames in a row is not moved by the second.
    const int joints = clip_->motion.skeleton.jointCount();
    int held = 0;
    bool wasHidden[kMaxJoints] = {};
    for (int i = kCoverFrom; i < kCoverFrom + 10; ++i) {
        const std::vector<std::uint8_t> frame = covered(*clip_, i);
        const Pose before = heldLoop->posture.pose();
        ASSERT_TRUE(heldLoop->posture.track(ImageView<const std::uint8_t>(frame.data(), clip_->camera.width,
                                                                          clip_->camera.height),
                                            out));
        EXPECT_EQ(out.completion.hidden, 0) << i;
        for (int j = 0; j < joints; ++j) {
            if (out.completed[j] && wasHidden[j]) {
                EXPECT_LT(before.rotation[j].angularDistance(heldLoop->posture.pose().rotation[j]), 1e-4)
                    << "frame " << i << " joint " << j;
                ++held;
            }
            wasHidden[j] = out.completed[j];
        }
    }
    EXPECT_GE(held, 4);

    // The prior acts as with completion: the same clip, uncovered, ends
    // nearer the basis' mean than without it.
    auto none = makeLoop(false);
    auto pulled = makeLoop(true, CompletionMethod::Temporal, weight, 0.0, false);
    const PosturePrior &prior = pulled->posture.prior();
    EXPECT_LT(distanceAfterTracking(*pulled, prior), 0.9 * distanceAfterTracking(*none, prior));
}

TEST_F(PostureTrackerTest, RejectsANegativeOrNonFinitePrior)
{
    auto loop = makeLoop(true);
    const Skeleton &skeleton = clip_->motion.skeleton;
    EXPECT_STREQ(loop->posture.configure(loop->tracker, skeleton, &loop->basis, CompletionOptions(), 1.0 / 30, -1.0)
                     .message(),
                 "posture prior weight -1 and radius 0 must be finite and not negative");
    EXPECT_FALSE(loop->posture.configure(loop->tracker, skeleton, &loop->basis, CompletionOptions(), 1.0 / 30, 1.0,
                                         std::nan("")));
}

}  // namespace
