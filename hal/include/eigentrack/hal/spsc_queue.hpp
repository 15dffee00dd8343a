#pragma once
// A fixed-size single-producer single-consumer queue without locks: the
// producer (a camera library's completion thread) never blocks and never
// allocates; push() fails when the queue is full. One slot is kept empty to
// tell full from empty, so it holds Capacity − 1 values.

#include <atomic>
#include <cstddef>

namespace eigentrack::hal {

template <typename T, std::size_t Capacity>
// cppcheck-suppress noConstructor ; head_ and tail_ are initialised; a slot is written before it is read
class SpscQueue {
    static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity must be a power of two");

public:
    // Producer side.
    bool push(const T &value)
    {
        const std::size_t head = head_.load(std::memory_order_relaxed);
        const std::size_t next = (head + 1) & (Capacity - 1);
        if (next == tail_.load(std::memory_order_acquire)) return false;
        items_[head] = value;
        head_.store(next, std::memory_order_release);
        return true;
    }

    // Consumer side.
    bool pop(T &value)
    {
        const std::size_t tail = tail_.load(std::memory_order_relaxed);
        if (tail == head_.load(std::memory_order_acquire)) return false;
        value = items_[tail];
        tail_.store((tail + 1) & (Capacity - 1), std::memory_order_release);
        return true;
    }

    bool empty() const { return tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_acquire); }
    static constexpr std::size_t capacity() { return Capacity - 1; }

private:
    // On separate cache lines, so that the two threads do not share one.
    alignas(64) std::atomic<std::size_t> head_{0};
    alignas(64) std::atomic<std::size_t> tail_{0};
    T items_[Capacity];
};

}  // namespace eigentrack::hal
