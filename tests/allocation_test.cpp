// The tracker allocates nothing per frame: every global operator new and
// delete and the C allocation functions are replaced by counting versions,
// armed only while the tracker runs, so anything that reaches the heap from
// track() (the core, Eigen, the standard library) is counted. Self-checks
// first prove that each path is counted, so the zero below is not vacuous.
//
// The C functions are interposed by defining them in this executable (the
// dynamic linker binds every caller, libstdc++ and libc included, to these)
// and forwarding to glibc's __libc_* entry points, as the glibc manual
// describes for replacing malloc.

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
#include "rendered_clip.hpp"
#include "test_data.hpp"

extern "C" {
void *__libc_malloc(std::size_t size);
void *__libc_calloc(std::size_t count, std::size_t size);
void *__libc_realloc(void *pointer, std::size_t size);
void *__libc_memalign(std::size_t alignment, std::size_t size);
void *__libc_valloc(std::size_t size);
void *__libc_pvalloc(std::size_t size);
void __libc_free(void *pointer);
}

namespace {

std::atomic<bool> gArmed{false};
std::atomic<long> gNewCalls{0};     // operator new / new[], every overload
std::atomic<long> gMallocCalls{0};  // malloc, calloc, realloc, memalign & co.
// Where the first counted allocation came from, for the failure message.
std::atomic<bool> gHaveFirst{false};
std::size_t gFirstSize = 0;
void *gFirstTrace[24];
int gFirstTraceDepth = 0;

void noteAllocation(std::atomic<long> &counter, std::size_t size)
{
    if (!gArmed.load(std::memory_order_relaxed)) return;
    counter.fetch_add(1, std::memory_order_relaxed);
    // backtrace() was called once before arming, so it does not allocate here.
    if (!gHaveFirst.exchange(true)) {
        gFirstSize = size;
        gFirstTraceDepth = backtrace(gFirstTrace, 24);
    }
}

void *newOrThrow(std::size_t size, std::size_t alignment)
{
    noteAllocation(gNewCalls, size);
    if (size == 0) size = 1;
    void *p = alignment > alignof(std::max_align_t) ? __libc_memalign(alignment, size) : __libc_malloc(size);
    if (!p) throw std::bad_alloc();
    return p;
}

void *newOrNull(std::size_t size, std::size_t alignment) noexcept
{
    noteAllocation(gNewCalls, size);
    if (size == 0) size = 1;
    return alignment > alignof(std::max_align_t) ? __libc_memalign(alignment, size) : __libc_malloc(size);
}

}  // namespace

// Every replaceable global allocation and deallocation function.
void *operator new(std::size_t size) { return newOrThrow(size, 0); }
void *operator new[](std::size_t size) { return newOrThrow(size, 0); }
void *operator new(std::size_t size, const std::nothrow_t &) noexcept { return newOrNull(size, 0); }
void *operator new[](std::size_t size, const std::nothrow_t &) noexcept { return newOrNull(size, 0); }
void *operator new(std::size_t size, std::align_val_t a) { return newOrThrow(size, static_cast<std::size_t>(a)); }
void *operator new[](std::size_t size, std::align_val_t a) { return newOrThrow(size, static_cast<std::size_t>(a)); }
void *operator new(std::size_t size, std::align_val_t a, const std::nothrow_t &) noexcept
{
    return newOrNull(size, static_cast<std::size_t>(a));
}
void *operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t &) noexcept
{
    return newOrNull(size, static_cast<std::size_t>(a));
}
void operator delete(void *p) noexcept { __libc_free(p); }
void operator delete[](void *p) noexcept { __libc_free(p); }
void operator delete(void *p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void *p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void *p, const std::nothrow_t &) noexcept { __libc_free(p); }
void operator delete[](void *p, const std::nothrow_t &) noexcept { __libc_free(p); }
void operator delete(void *p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void *p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void *p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void *p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void *p, std::align_val_t, const std::nothrow_t &) noexcept { __libc_free(p); }
void operator delete[](void *p, std::align_val_t, const std::nothrow_t &) noexcept { __libc_free(p); }

// The C allocation functions (malloc, free, calloc and realloc must be
// replaced together; the aligned ones so that nothing bypasses the count).
extern "C" {
void *malloc(std::size_t size) noexcept
{
    noteAllocation(gMallocCalls, size);
    return __libc_malloc(size);
}
void *calloc(std::size_t count, std::size_t size) noexcept
{
    noteAllocation(gMallocCalls, count * size);
    return __libc_calloc(count, size);
}
void *realloc(void *pointer, std::size_t size) noexcept
{
    noteAllocation(gMallocCalls, size);
    return __libc_realloc(pointer, size);
}
void free(void *pointer) noexcept { __libc_free(pointer); }
void *memalign(std::size_t alignment, std::size_t size) noexcept
{
    noteAllocation(gMallocCalls, size);
    return __libc_memalign(alignment, size);
}
void *aligned_alloc(std::size_t alignment, std::size_t size) noexcept
{
    noteAllocation(gMallocCalls, size);
    return __libc_memalign(alignment, size);
}
int posix_memalign(void **out, std::size_t alignment, std::size_t size) noexcept
{
    noteAllocation(gMallocCalls, size);
    if (alignment < sizeof(void *) || (alignment & (alignment - 1)) != 0) return EINVAL;
    void *p = __libc_memalign(alignment, size);
    if (!p) return ENOMEM;
    *out = p;
    return 0;
}
void *valloc(std::size_t size) noexcept
{
    noteAllocation(gMallocCalls, size);
    return __libc_valloc(size);
}
void *pvalloc(std::size_t size) noexcept
{
    noteAllocation(gMallocCalls, size);
    return __libc_pvalloc(size);
}
}

namespace {

using namespace eigentrack;

struct AllocationCounts {
    long news = 0;
    long mallocs = 0;
    long total() const { return news + mallocs; }
};

// Counts the allocations of everything between construction and stop().
class CountingWindow {
public:
    CountingWindow()
    {
        static bool warmedUp = false;
        if (!warmedUp) {
            void *frames[2];
            backtrace(frames, 2);  // loads the unwinder now, not inside a counted malloc
            warmedUp = true;
        }
        gHaveFirst = false;
        gNewCalls = 0;
        gMallocCalls = 0;
        gArmed = true;
    }
    ~CountingWindow() { gArmed = false; }
    AllocationCounts stop()
    {
        gArmed = false;
        return AllocationCounts{gNewCalls.load(), gMallocCalls.load()};
    }
};

// The first counted allocation's size and call stack (addr2line resolves the
// "exe(+0x…)" offsets), or "" when there was none.
std::string firstAllocation()
{
    if (!gHaveFirst) return "";
    std::ostringstream out;
    out << "first allocation: " << gFirstSize << " bytes, from\n";
    char **symbols = backtrace_symbols(gFirstTrace, gFirstTraceDepth);
    for (int i = 1; i < gFirstTraceDepth; ++i) out << "    " << (symbols ? symbols[i] : "?") << "\n";
    std::free(symbols);
    return out.str();
}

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
    EXPECT_EQ(gNewCalls.load() + gMallocCalls.load(), 0);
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
