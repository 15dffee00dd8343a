// The tracker allocates nothing per frame: every global operator new and
// delete and the C allocation functions are replaced by counting versions
// (tests/support/allocation_counter.cpp), armed only while the tracker runs,
// so anything that reaches the heap from track() (the core, Eigen, the
// standard library) is counted. Self-checks first prove that each path is
// counted, so the zero below is not vacuous.

#include <execinfo.h>
#include <gtest/gtest.h>
#include <malloc.h>

#include <Eigen/Core>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "eigentrack/gradient_tracker.hpp"
#include "eigentrack/basis_file.hpp"
#include "eigentrack/posture_completion.hpp"
#include "eigentrack/host/joint_limits_io.hpp"
#include "posture_fixtures.hpp"
#include "allocation_counter.hpp"
#include "rendered_clip.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;
using test::AllocationCounts;
using test::CountingWindow;
using test::firstAllocation;

// Keeps the optimiser from removing an allocation whose result is unused.
void escape(void *p) { asm volatile("" : : "g"(p) : "memory"); }

// Called through volatile pointers, so the compiler cannot elide or fold them.
void *(*volatile gMalloc)(std::size_t) = &std::malloc;
void *(*volatile gCalloc)(std::size_t, std::size_t) = &std::calloc;
void *(*volatile gRealloc)(void *, std::size_t) = &std::realloc;
int (*volatile gPosixMemalign)(void **, std::size_t, std::size_t) = &posix_memalign;

TEST(AllocationCounter, CountsOperatorNewOfAStandardContainer)
{
    CountingWindow window;
    std::vector<int> values(100, 7);
    escape(values.data());
    const AllocationCounts counts = window.stop();
    EXPECT_EQ(counts.news, 1);
    EXPECT_EQ(counts.mallocs, 0);  // operator new goes to __libc_malloc directly
    const std::string where = firstAllocation();
    EXPECT_NE(where.find("first allocation: 400 bytes, from\n"), std::string::npos) << where;
}

TEST(AllocationCounter, CountsEveryOperatorNewOverload)
{
    CountingWindow window;
    void *a = ::operator new(16);
    void *b = ::operator new[](16);
    void *c = ::operator new(16, std::nothrow);
    void *d = ::operator new[](16, std::nothrow);
    void *e = ::operator new(16, std::align_val_t(64));
    void *f = ::operator new[](16, std::align_val_t(64));
    void *g = ::operator new(16, std::align_val_t(64), std::nothrow);
    void *h = ::operator new[](16, std::align_val_t(64), std::nothrow);
    const AllocationCounts counts = window.stop();
    EXPECT_EQ(counts.news, 8);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(e) % 64, 0u);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(h) % 64, 0u);
    ::operator delete(a);
    ::operator delete[](b);
    ::operator delete(c, std::nothrow);
    ::operator delete[](d, std::nothrow);
    ::operator delete(e, std::align_val_t(64));
    ::operator delete[](f, std::align_val_t(64));
    ::operator delete(g, std::align_val_t(64), std::nothrow);
    ::operator delete[](h, std::align_val_t(64), std::nothrow);
}

TEST(AllocationCounter, CountsTheCAllocationFunctions)
{
    CountingWindow window;
    void *a = gMalloc(64);
    void *b = gCalloc(4, 16);
    void *c = gRealloc(nullptr, 32);
    void *d = nullptr;
    const int rc = gPosixMemalign(&d, 64, 32);
    const AllocationCounts counts = window.stop();
    EXPECT_EQ(counts.mallocs, 4);
    EXPECT_EQ(counts.news, 0);
    EXPECT_EQ(rc, 0);
    std::free(a);
    std::free(b);
    std::free(c);
    std::free(d);
}

TEST(AllocationCounter, CountsADynamicEigenMatrix)
{
    CountingWindow window;
    Eigen::MatrixXf m(100, 100);
    escape(m.data());
    const AllocationCounts counts = window.stop();
    EXPECT_EQ(counts.total(), 1);
}

TEST(AllocationCounter, CountsNothingWhileDisarmed)
{
    CountingWindow window;
    window.stop();
    std::vector<int> values(100, 7);
    escape(values.data());
    EXPECT_EQ(test::countsSoFar().total(), 0);
}

// The tracker lives in static storage, as on the target.
GradientTracker gTracker;

struct TrackingTotals {
    AllocationCounts allocations;
    Status firstError;
    int frames = 0;
    long features = 0;
    long contourPoints = 0;
    long iterations = 0;
    int reacquired = 0;
};

class TrackerAllocation : public ::testing::Test {
protected:
    static constexpr int kTrackedFrames = 100;

    static void SetUpTestSuite()
    {
        clip_ = new test::RenderedClip(
            test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, kTrackedFrames + 1, 320, 240));
    }
    static void TearDownTestSuite()
    {
        delete clip_;
        clip_ = nullptr;
    }

    // Configures and initialises outside the window, then counts every
    // allocation of kTrackedFrames calls of track().
    static TrackingTotals trackCounting(const TrackerConfig &config, const JointLimits *limits)
    {
        TrackingTotals totals;
        const test::RenderedClip &clip = *clip_;
        Expected<ParameterLayout> layout = ParameterLayout::create(clip.motion.skeleton);
        if (!layout.isOk()) {
            totals.firstError = layout.status();
            return totals;
        }
        totals.firstError = gTracker.configure(clip.motion.skeleton, clip.shape, *layout, clip.camera, config, limits);
        if (!totals.firstError.isOk()) return totals;
        totals.firstError = gTracker.initialize(clip.frame(0), clip.truth(0));
        if (!totals.firstError.isOk()) return totals;

        CountingWindow window;
        for (int f = 1; f <= kTrackedFrames && f < clip.frameCount(); ++f) {
            TrackResult result;
            const Status status = gTracker.track(clip.frame(f), result);
            if (!status.isOk() && totals.firstError.isOk()) totals.firstError = status;
            ++totals.frames;
            totals.features += result.features;
            totals.contourPoints += result.contourPoints;
            totals.iterations += result.iterations;
            totals.reacquired += result.reacquired;
        }
        totals.allocations = window.stop();
        return totals;
    }

    static void expectNoAllocation(const TrackingTotals &totals)
    {
        ASSERT_TRUE(totals.firstError.isOk()) << totals.firstError.message();
        // The tracker really ran: 100 frames with feature points and iterations.
        EXPECT_EQ(totals.frames, kTrackedFrames);
        EXPECT_GT(totals.features, 100L * totals.frames);
        EXPECT_GT(totals.iterations, totals.frames);
        EXPECT_EQ(totals.allocations.news, 0) << firstAllocation();
        EXPECT_EQ(totals.allocations.mallocs, 0) << firstAllocation();
        std::printf("%d frames: %ld operator new, %ld malloc-family calls; %.0f features, %.0f contour points, "
                    "%.1f iterations per frame\n",
                    totals.frames, totals.allocations.news, totals.allocations.mallocs,
                    double(totals.features) / totals.frames, double(totals.contourPoints) / totals.frames,
                    double(totals.iterations) / totals.frames);
    }

    static test::RenderedClip *clip_;
};

test::RenderedClip *TrackerAllocation::clip_ = nullptr;

TEST_F(TrackerAllocation, DefaultConfigurationAllocatesNothingPerFrame)
{
    expectNoAllocation(trackCounting(TrackerConfig(), nullptr));
}

TEST_F(TrackerAllocation, DefaultConfigurationWithJointLimitsAllocatesNothingPerFrame)
{
    const JointLimits limits =
        host::learnJointLimits(clip_->motion.skeleton, {test::dataPath("cmu/131_02.bvh")}, 10 * M_PI / 180);
    expectNoAllocation(trackCounting(TrackerConfig(), &limits));
}

// Re-acquisition tried on every frame of a clip whose person jumps 0.8 m
// sideways at frame 50: its blobs, candidate poses and solves, and the move
// it takes, stay off the heap too.
TEST(ReacquisitionAllocation, TriedOnEveryFrameAndTakenAfterAJumpAllocatesNothing)
{
    const test::RenderedClip clip =
        test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, 101, 320, 240, 50, 800.0);
    Expected<ParameterLayout> layout = ParameterLayout::create(clip.motion.skeleton);
    ASSERT_TRUE(layout.isOk()) << layout.status().message();
    TrackerConfig config;
    config.reacquireInterval = 1;
    config.reacquireOverlap = 1.0f;
    Status st = gTracker.configure(clip.motion.skeleton, clip.shape, *layout, clip.camera, config, nullptr);
    ASSERT_TRUE(st.isOk()) << st.message();
    st = gTracker.initialize(clip.frame(0), clip.truth(0));
    ASSERT_TRUE(st.isOk()) << st.message();
    int taken = 0;
    CountingWindow window;
    for (int f = 1; f < clip.frameCount(); ++f) {
        TrackResult result;
        st = gTracker.track(clip.frame(f), result);
        if (!st.isOk()) break;
        taken += result.reacquired;
    }
    const AllocationCounts counts = window.stop();
    ASSERT_TRUE(st.isOk()) << st.message();
    std::printf("100 frames, re-acquisition tried on each: taken %d times; %ld operator new, %ld malloc-family\n",
                taken, counts.news, counts.mallocs);
    EXPECT_GT(taken, 0);
    EXPECT_EQ(counts.news, 0) << firstAllocation();
    EXPECT_EQ(counts.mallocs, 0) << firstAllocation();
}

TEST_F(TrackerAllocation, PaperConfigurationAllocatesNothingPerFrame)
{
    expectNoAllocation(trackCounting(TrackerConfig::paper(), nullptr));
}

// Completion runs every frame on the device: 1000 completions of every
// method, with masks that change each frame, reach the heap zero times.
TEST(CompletionAllocation, ThousandCompletionsOfEveryMethodAllocateNothing)
{
    const test::ThreeJointModel model = test::threeJointModel();
    std::mt19937 rng(2);
    const Eigen::MatrixXd v = test::randomRotation(9, rng);
    const Eigen::VectorXd mean = Eigen::VectorXd::Zero(9);
    const Eigen::VectorXd lambda = Eigen::VectorXd::LinSpaced(9, 0.3, 0.01);
    auto statistics = std::make_unique<PostureStatistics>();
    statistics->reset(9, 30.0);
    std::vector<PostureVector> samples;
    for (int i = 0; i < 2000; ++i) {
        samples.push_back(test::gaussianSample(mean, v, lambda, rng));
        statistics->addFrame(samples.back());
    }
    std::unique_ptr<EigenBasis> basis = test::buildBasis(model, *statistics);
    ASSERT_TRUE(basis);
    auto completer = std::make_unique<PostureCompleter>();
    for (CompletionMethod method : {CompletionMethod::Mean, CompletionMethod::Paper, CompletionMethod::LeastSquares,
                                    CompletionMethod::Regularised, CompletionMethod::Temporal}) {
        for (bool adaptive : {false, true}) {
            CompletionOptions options;
            options.method = method;
            options.adaptive = adaptive;
            ASSERT_TRUE(completer->configure(*basis, options));
            long failures = 0;
            double checksum = 0.0;
            CountingWindow window;
            for (int i = 0; i < 1000; ++i) {
                PostureVector x = samples[i];
                PostureMask mask = PostureMask::all(9);
                // Hide a different joint most frames, none every fifth.
                if (i % 5) mask.observed[3 * (i % 3)] = mask.observed[3 * (i % 3) + 1] = mask.observed[3 * (i % 3) + 2] = false;
                Expected<Completion> result = completer->complete(x, mask, 1.0 / 30.0);
                failures += !result.isOk();
                checksum += x.sum();
            }
            const AllocationCounts counts = window.stop();
            EXPECT_EQ(failures, 0) << completionMethodName(method);
            EXPECT_TRUE(std::isfinite(checksum));
            EXPECT_EQ(counts.total(), 0) << completionMethodName(method) << (adaptive ? " adaptive\n" : "\n")
                                         << firstAllocation();
        }
    }
}

// The device loads its basis into fixed storage: reading and validating a
// basis file reaches the heap zero times (no stdio buffer either).
TEST(BasisFileAllocation, LoadingTheShippedBasisAllocatesNothing)
{
    auto basis = std::make_unique<EigenBasis>();
    const std::string path = test::dataPath("basis/cmu.etb");
    CountingWindow window;
    const Status status = readBasisFile(path.c_str(), *basis);
    const AllocationCounts counts = window.stop();
    ASSERT_TRUE(status) << status.message();
    EXPECT_EQ(counts.total(), 0) << firstAllocation();
    EXPECT_EQ(basis->size(), 54);
}

}  // namespace
