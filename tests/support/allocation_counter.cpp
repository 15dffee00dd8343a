// The counting allocation functions of the allocation tests: every global
// operator new and delete and the C allocation functions are replaced, and
// count while a CountingWindow is open, so that anything reaching the heap
// (the core, Eigen, the standard library, libc) is seen.
//
// The C functions are interposed by defining them in the executable (the
// dynamic linker binds every caller, libstdc++ and libc included, to these)
// and forwarding to glibc's __libc_* entry points, as the glibc manual
// describes for replacing malloc. Link this only into allocation tests.

#include "allocation_counter.hpp"

#include <execinfo.h>
#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <sstream>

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


namespace eigentrack::test {

CountingWindow::CountingWindow()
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

CountingWindow::~CountingWindow() { gArmed = false; }

AllocationCounts CountingWindow::stop()
{
    gArmed = false;
    return countsSoFar();
}

AllocationCounts countsSoFar() { return AllocationCounts{gNewCalls.load(), gMallocCalls.load()}; }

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

}  // namespace eigentrack::test
