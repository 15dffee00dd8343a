#pragma once
// Counting every heap allocation of a stretch of code (operator new in all
// its forms, malloc and the other C allocation functions), for the tests
// that prove a loop allocates nothing. allocation_counter.cpp replaces the
// allocation functions of the whole executable: link it (the
// eigentrack_allocation_counter library) only into *allocation* tests.

#include <string>

namespace eigentrack::test {

struct AllocationCounts {
    long news = 0;
    long mallocs = 0;
    long total() const { return news + mallocs; }
};

// Counts the allocations of everything between construction and stop().
class CountingWindow {
public:
    CountingWindow();
    ~CountingWindow();
    CountingWindow(const CountingWindow &) = delete;
    CountingWindow &operator=(const CountingWindow &) = delete;
    AllocationCounts stop();
};

// The counts of the last window, open or stopped.
AllocationCounts countsSoFar();

// The first counted allocation's size and call stack (addr2line resolves the
// "exe(+0x…)" offsets), or "" when there was none.
std::string firstAllocation();

}  // namespace eigentrack::test
