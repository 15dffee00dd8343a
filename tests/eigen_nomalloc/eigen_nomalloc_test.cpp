// Eigen never allocates inside the tracker: with EIGEN_RUNTIME_NO_MALLOC and
// Eigen::internal::set_is_malloc_allowed(false) around every track() call,
// any heap allocation by Eigen (a dynamic temporary, an unsized solver)
// trips eigen_assert. This executable and its copy of the core are compiled
// with eigen_assert_hook.hpp (see ../eigen_nomalloc.cmake), which records
// the failure even in release builds. The self-checks prove that the flag
// trips both here and inside the core library's own translation units.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdio>

#include "eigen_nomalloc_probe.hpp"
#include "eigentrack/gradient_tracker.hpp"
#include "eigentrack/host/joint_limits_io.hpp"
#include "rendered_clip.hpp"
#include "test_data.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "eigen_nomalloc_test must be compiled with EIGEN_RUNTIME_NO_MALLOC (tests/eigen_nomalloc.cmake)"
#endif

namespace {

using namespace eigentrack;
using eigentrack_eigen_check::gAsserts;

void resetAsserts() { gAsserts = eigentrack_eigen_check::AssertRecord(); }

std::string describeAsserts()
{
    if (gAsserts.failures == 0) return "no eigen_assert failed";
    return std::to_string(gAsserts.failures) + " eigen_assert failures; the first: " + gAsserts.expression + " at " +
           gAsserts.file + ":" + std::to_string(gAsserts.line);
}

// Forbids Eigen's heap for the object's lifetime.
class NoEigenMalloc {
public:
    NoEigenMalloc() { Eigen::internal::set_is_malloc_allowed(false); }
    ~NoEigenMalloc() { Eigen::internal::set_is_malloc_allowed(true); }
};

void escape(void *p) { asm volatile("" : : "g"(p) : "memory"); }

TEST(EigenNoMalloc, ADynamicMatrixTripsTheCheckInTheTest)
{
    resetAsserts();
    {
        NoEigenMalloc forbid;
        Eigen::MatrixXf m(100, 100);
        escape(m.data());
    }
    EXPECT_EQ(gAsserts.failures, 1) << describeAsserts();
    ASSERT_NE(gAsserts.expression, nullptr);
    EXPECT_NE(std::string(gAsserts.expression).find("heap allocation is forbidden"), std::string::npos)
        << describeAsserts();
    resetAsserts();
}

TEST(EigenNoMalloc, ADynamicVectorTripsTheCheckInTheCoreLibrary)
{
    resetAsserts();
    int sum = 0;
    {
        NoEigenMalloc forbid;
        sum = test::allocateEigenVectorInTheCore(10);
    }
    EXPECT_EQ(sum, 10);
    EXPECT_EQ(gAsserts.failures, 1) << describeAsserts();
    resetAsserts();
}

TEST(EigenNoMalloc, AllowedAllocationsDoNotTrip)
{
    resetAsserts();
    Eigen::MatrixXf m(100, 100);
    escape(m.data());
    EXPECT_EQ(test::allocateEigenVectorInTheCore(10), 10);
    EXPECT_EQ(gAsserts.failures, 0) << describeAsserts();
}

// The tracker lives in static storage, as on the target.
GradientTracker gTracker;

class EigenNoMallocTracker : public ::testing::Test {
protected:
    static constexpr int kTrackedFrames = 100;

    static void SetUpTestSuite()
    {
        resetAsserts();
        clip_ = new test::RenderedClip(
            test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, kTrackedFrames + 1, 320, 240));
        setupAsserts_ = gAsserts;
    }
    static void TearDownTestSuite()
    {
        delete clip_;
        clip_ = nullptr;
    }

    // Configures and initialises with Eigen's heap allowed, then tracks
    // kTrackedFrames frames with it forbidden; the failures of Eigen's checks
    // in each phase go to setup and tracking.
    static void track(const TrackerConfig &config, const JointLimits *limits)
    {
        const test::RenderedClip &clip = *clip_;
        resetAsserts();
        Expected<ParameterLayout> layout = ParameterLayout::create(clip.motion.skeleton);
        ASSERT_TRUE(layout.isOk()) << layout.status().message();
        Status status = gTracker.configure(clip.motion.skeleton, clip.shape, *layout, clip.camera, config, limits);
        ASSERT_TRUE(status.isOk()) << status.message();
        status = gTracker.initialize(clip.frame(0), clip.truth(0));
        ASSERT_TRUE(status.isOk()) << status.message();
        EXPECT_EQ(gAsserts.failures, 0) << "configure/initialize: " << describeAsserts();

        resetAsserts();
        long features = 0, iterations = 0;
        int frames = 0;
        Status firstError;
        for (int f = 1; f <= kTrackedFrames && f < clip.frameCount(); ++f) {
            TrackResult result;
            {
                NoEigenMalloc forbid;
                status = gTracker.track(clip.frame(f), result);
            }
            if (!status.isOk() && firstError.isOk()) firstError = status;
            features += result.features;
            iterations += result.iterations;
            ++frames;
        }
        EXPECT_TRUE(firstError.isOk()) << firstError.message();
        EXPECT_EQ(frames, kTrackedFrames);
        EXPECT_GT(features, 100L * frames);
        EXPECT_GT(iterations, frames);
        EXPECT_EQ(gAsserts.failures, 0) << "track: " << describeAsserts();
        std::printf("%d frames tracked with Eigen's heap forbidden: %d eigen_assert failures\n", frames,
                    gAsserts.failures);
    }

    static test::RenderedClip *clip_;
    static eigentrack_eigen_check::AssertRecord setupAsserts_;
};

test::RenderedClip *EigenNoMallocTracker::clip_ = nullptr;
eigentrack_eigen_check::AssertRecord EigenNoMallocTracker::setupAsserts_;

TEST_F(EigenNoMallocTracker, RenderingTheClipPassesEigensChecks)
{
    EXPECT_EQ(setupAsserts_.failures, 0) << setupAsserts_.failures << " failures; the first: "
                                         << (setupAsserts_.expression ? setupAsserts_.expression : "") << " at "
                                         << (setupAsserts_.file ? setupAsserts_.file : "") << ":"
                                         << setupAsserts_.line;
}

TEST_F(EigenNoMallocTracker, DefaultConfiguration) { track(TrackerConfig(), nullptr); }

TEST_F(EigenNoMallocTracker, DefaultConfigurationWithJointLimits)
{
    const JointLimits limits =
        host::learnJointLimits(clip_->motion.skeleton, {test::dataPath("cmu/131_02.bvh")}, 10 * M_PI / 180);
    track(TrackerConfig(), &limits);
}

TEST_F(EigenNoMallocTracker, PaperConfiguration) { track(TrackerConfig::paper(), nullptr); }

}  // namespace
