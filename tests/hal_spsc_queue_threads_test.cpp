// The hand-over between a camera library's completion thread and the
// tracker's thread, as LibcameraSource does it (hal/src/libcamera_source.cpp):
// the completion handler pushes a request's index into a SpscQueue, counts a
// full queue as an overflow and writes an eventfd; the consumer checks the
// disconnect flag, pops, and polls the eventfd when the queue is empty, then
// reads the request's buffer and requeues it. Here a second thread plays
// libcamera, filling a buffer before completing it, so that ThreadSanitizer
// (tools/scripts/sanitize.sh tsan) sees every access the real path makes.
// The counts are fixed and the checks exact; the poll timeout only turns a
// hang into a failure.

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <functional>
#include <thread>

#include "eigentrack/hal/spsc_queue.hpp"

using eigentrack::hal::SpscQueue;

namespace {

constexpr int kRequests = 4;  // buffers in flight, as LibcameraSource's kMaxRequests
constexpr int kBufferBytes = 256;
constexpr int kHangGuardMs = 20000;

// One request's buffer: written by the "camera" before completion, read by
// the consumer after the pop, as the frame metadata and the mapped pixels.
struct Request {
    std::uint32_t sequence = 0;
    std::uint8_t pixels[kBufferBytes] = {};
};

// The state LibcameraSource::Impl shares with libcamera's thread, and the
// requeue path (Camera::queueRequest) as a queue back to the camera.
struct CaptureChannel {
    Request requests[kRequests];
    SpscQueue<int, 16> completed;
    SpscQueue<int, 16> requeued;  // consumer -> camera: the request may be filled again
    std::atomic<bool> disconnected{false};
    std::atomic<long long> overflows{0};
    int eventFd = -1;

    CaptureChannel() : eventFd(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {}
    ~CaptureChannel()
    {
        if (eventFd >= 0) ::close(eventFd);
    }
    CaptureChannel(const CaptureChannel &) = delete;
    CaptureChannel &operator=(const CaptureChannel &) = delete;

    // The camera's thread: LibcameraSource::Impl::onRequestCompleted.
    void complete(int index)
    {
        if (!completed.push(index)) overflows.fetch_add(1, std::memory_order_relaxed);
        const std::uint64_t one = 1;
        (void)!::write(eventFd, &one, sizeof(one));
    }
    // The camera's thread: LibcameraSource::Impl::onDisconnected.
    void disconnect()
    {
        disconnected.store(true, std::memory_order_release);
        const std::uint64_t one = 1;
        (void)!::write(eventFd, &one, sizeof(one));
    }
};

enum class Wait { Frame, Disconnected, Hang, PollFailed };

// The consumer's side of LibcameraSource::waitFrame(): disconnect flag, pop,
// else poll the eventfd and drain it. Adds what it drained to *wakeups.
Wait waitForRequest(CaptureChannel &channel, int &index, std::uint64_t &wakeups)
{
    for (;;) {
        if (channel.disconnected.load(std::memory_order_acquire)) return Wait::Disconnected;
        if (channel.completed.pop(index)) return Wait::Frame;
        pollfd pfd{channel.eventFd, POLLIN, 0};
        const int ready = ::poll(&pfd, 1, kHangGuardMs);
        if (ready < 0 && errno == EINTR) continue;
        if (ready < 0) return Wait::PollFailed;
        if (ready == 0) return Wait::Hang;
        std::uint64_t count = 0;
        if (::read(channel.eventFd, &count, sizeof(count)) == sizeof(count)) wakeups += count;
    }
}

// What the eventfd still holds (it is non-blocking: 0 when empty).
std::uint64_t drainEventFd(int eventFd)
{
    std::uint64_t count = 0;
    return ::read(eventFd, &count, sizeof(count)) == sizeof(count) ? count : 0;
}

// Before the camera starts (Camera::start with every request queued).
void queueEveryRequest(CaptureChannel &channel)
{
    for (int i = 0; i < kRequests; ++i) channel.requeued.push(i);
}

// The camera's thread: fills each requeued request with frame `sequence`
// and completes it, for `frames` frames, recycling the kRequests buffers.
// Gives up when the test has disconnected it (a failed consumer).
void runCamera(CaptureChannel &channel, int frames)
{
    for (int sequence = 0; sequence < frames; ++sequence) {
        int index = -1;
        while (!channel.requeued.pop(index)) {
            if (channel.disconnected.load(std::memory_order_acquire)) return;
            std::this_thread::yield();
        }
        Request &request = channel.requests[index];
        request.sequence = static_cast<std::uint32_t>(sequence);
        for (std::uint8_t &p : request.pixels) p = static_cast<std::uint8_t>(sequence);
        channel.complete(index);
    }
}

TEST(HalSpscQueueThreads, EveryCompletedRequestReachesTheConsumerWithItsBufferInOrder)
{
    constexpr int kFrames = 20000;
    CaptureChannel channel;
    ASSERT_GE(channel.eventFd, 0);
    queueEveryRequest(channel);
    std::thread camera(runCamera, std::ref(channel), kFrames);

    int received = 0, wrongBuffers = 0, outOfOrder = 0;
    std::uint64_t wakeups = 0;
    Wait last = Wait::Frame;
    while (received < kFrames) {
        int index = -1;
        last = waitForRequest(channel, index, wakeups);
        if (last != Wait::Frame) break;
        const Request &request = channel.requests[index];
        if (request.sequence != static_cast<std::uint32_t>(received)) ++outOfOrder;
        for (std::uint8_t p : request.pixels)
            if (p != static_cast<std::uint8_t>(request.sequence)) {
                ++wrongBuffers;
                break;
            }
        ++received;
        channel.requeued.push(index);  // LibcameraSource::release(): Camera::queueRequest
    }
    if (last != Wait::Frame) channel.disconnect();  // so that a stuck camera thread is not waited for in vain
    camera.join();
    wakeups += drainEventFd(channel.eventFd);

    EXPECT_EQ(last, Wait::Frame);
    EXPECT_EQ(received, kFrames);
    EXPECT_EQ(outOfOrder, 0);
    EXPECT_EQ(wrongBuffers, 0);
    EXPECT_EQ(channel.overflows.load(), 0);  // never more than kRequests in flight
    EXPECT_EQ(wakeups, static_cast<std::uint64_t>(kFrames));  // one eventfd write per completion
    EXPECT_TRUE(channel.completed.empty());
}

TEST(HalSpscQueueThreads, AFullQueueCountsOverflowsAndLosesNothingElse)
{
    // The camera completes faster than anyone consumes (no requeue): every
    // completion is either handed over, in order, or counted as an overflow.
    constexpr int kCompletions = 5000;
    CaptureChannel channel;
    ASSERT_GE(channel.eventFd, 0);
    std::atomic<bool> cameraDone{false};
    std::thread camera([&] {
        for (int i = 0; i < kCompletions; ++i) channel.complete(i);
        cameraDone.store(true, std::memory_order_release);
    });

    int received = 0, outOfOrder = 0, previous = -1;
    for (;;) {
        const bool done = cameraDone.load(std::memory_order_acquire);
        int value = -1;
        while (channel.completed.pop(value)) {
            if (value <= previous) ++outOfOrder;
            previous = value;
            ++received;
        }
        if (done) break;
        std::this_thread::yield();
    }
    camera.join();

    EXPECT_EQ(outOfOrder, 0);
    EXPECT_EQ(received + channel.overflows.load(), kCompletions);
    EXPECT_EQ(drainEventFd(channel.eventFd), static_cast<std::uint64_t>(kCompletions));
}

TEST(HalSpscQueueThreads, ADisconnectWakesTheWaitingConsumerAfterItsLastFrame)
{
    constexpr int kFrames = 100;
    CaptureChannel channel;
    ASSERT_GE(channel.eventFd, 0);
    queueEveryRequest(channel);
    std::thread camera([&] {
        runCamera(channel, kFrames);
        // Unplugged once the consumer has requeued every buffer, so that it
        // is waiting (or about to) when the disconnect comes.
        int back = 0, index = -1;
        while (back < kRequests && !channel.disconnected.load(std::memory_order_acquire))
            if (channel.requeued.pop(index))
                ++back;
            else
                std::this_thread::yield();
        channel.disconnect();
    });

    int received = 0;
    std::uint64_t wakeups = 0;
    Wait last = Wait::Frame;
    for (;;) {
        int index = -1;
        last = waitForRequest(channel, index, wakeups);
        if (last != Wait::Frame) break;
        ++received;
        channel.requeued.push(index);
    }
    if (last != Wait::Disconnected) channel.disconnect();
    camera.join();

    EXPECT_EQ(last, Wait::Disconnected);
    EXPECT_EQ(received, kFrames);
    EXPECT_EQ(channel.overflows.load(), 0);
}

}  // namespace
