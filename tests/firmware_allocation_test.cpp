// eigentrackd's running loop allocates nothing: 1000 frames of
// Daemon::step() (capture from a looping file source, track, complete,
// emit JSON lines, BVH frames with periodic flushes, VMC bundles over UDP,
// periodic stats) with every allocation function counting.
//
// The counting replacements are those of allocation_test.cpp (same
// interposition of operator new and the C functions); see there for why
// they catch every path, and its self-checks.

#include <execinfo.h>
#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <sstream>
#include <string>

#include "eigentrack/bvh.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/firmware/daemon.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/y4m.hpp"
#include "firmware_vmc_receiver.hpp"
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


// Static, as on the device.
firmware::Daemon gDaemon;

// The first 30 frames of CMU 131_01 at 160 x 120 as a sequence on disk.
std::string writeSequence()
{
    const std::string dir = test::makeTempDir("fw-alloc");
    const test::RenderedClip clip = test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, 30, 160, 120);
    Y4mWriter video;
    EXPECT_TRUE(video.open((dir + "/video.y4m").c_str(), 160, 120, 30, 1, Y4mColour::Mono));
    for (int f = 0; f < clip.frameCount(); ++f) EXPECT_TRUE(video.writeFrame(clip.frame(f)));
    EXPECT_TRUE(video.close());
    EXPECT_TRUE(saveCamera((dir + "/camera.json").c_str(), clip.camera));
    EXPECT_TRUE(saveShape((dir + "/shape.json").c_str(), clip.motion.skeleton, clip.shape));
    BvhWriter truth;
    EXPECT_TRUE(truth.open((dir + "/truth.bvh").c_str(), clip.motion.skeleton, 1.0 / 30));
    EXPECT_TRUE(truth.writeFrame(clip.motion.frames[0].data()));
    EXPECT_TRUE(truth.close());
    return dir;
}

TEST(FirmwareAllocation, TheRunningLoopAllocatesNothingOver1000Frames)
{
    const std::string dir = writeSequence();
    test::VmcReceiver receiver;
    auto config = std::make_unique<firmware::DaemonConfig>();
    for (const std::string &set :
         {"source=file:" + dir + "/video.y4m", std::string("capture.paced=false"), std::string("capture.loop=true"),
          "model.camera=" + dir + "/camera.json", "model.skeleton=" + dir + "/truth.bvh",
          "model.shape=" + dir + "/shape.json", "output.json=" + dir + "/run.jsonl", "output.bvh=" + dir + "/run.bvh",
          std::string("output.bvh_flush_frames=10"),
          // Fewer points than the default: the same code paths, and 1000
          // frames stay quick under the cross build's emulator too.
          std::string("tracker.features=150"), "output.vmc_port=" + std::to_string(receiver.port()),
          std::string("output.stats_seconds=0.2")})
        ASSERT_TRUE(firmware::applyOverride(set.c_str(), *config)) << set;
    const Status ready = gDaemon.setUp(*config);
    ASSERT_TRUE(ready) << ready.message();
    // Warm-up outside the window: the first frame initialises the tracker,
    // the first writes give the streams their buffers.
    for (int i = 0; i < 40; ++i) ASSERT_TRUE(gDaemon.step());

    Status failed;
    CountingWindow window;
    for (int i = 0; i < 1000 && failed.isOk(); ++i) failed = gDaemon.step();
    const AllocationCounts counts = window.stop();
    ASSERT_TRUE(failed) << failed.message();
    const long long packets = gDaemon.vmc().stats().packets;
    ASSERT_TRUE(gDaemon.shutDown("test done"));

    const firmware::DaemonStats &stats = gDaemon.stats();
    EXPECT_EQ(stats.frames, 1040);
    EXPECT_EQ(stats.skipped, 0);
    EXPECT_EQ(packets, 1040);
    EXPECT_EQ(counts.news, 0) << firstAllocation();
    EXPECT_EQ(counts.mallocs, 0) << firstAllocation();
    std::printf("1000 frames of the loop: %ld operator new, %ld malloc-family calls; %lld VMC packets, "
                "%lld divergences, %lld lost\n",
                counts.news, counts.mallocs, packets, stats.divergences, stats.lostFrames);
}

}  // namespace
