// FrameOrderCheck: every frame is judged against the last one accepted, by
// capture time; SequenceGaps: the sources' drop count, which a repeated or
// older number must not disturb.
#include "eigentrack/hal/frame_order.hpp"

#include <gtest/gtest.h>

#include "eigentrack/hal/frame_source.hpp"

using namespace eigentrack::hal;

namespace {

constexpr std::int64_t kPeriod = 33333333;  // 30 fps

std::int64_t at(int frame)
{
    return 5000000000LL + frame * kPeriod;
}

TEST(HalFrameOrder, InOrderFramesAreNextAfterTheFirst)
{
    FrameOrderCheck check;
    EXPECT_EQ(check.check(7, at(0), 0).order, FrameOrder::First);
    for (int f = 1; f < 5; ++f) {
        const FrameOrderResult r = check.check(7 + f, at(f), 0);
        EXPECT_EQ(r.order, FrameOrder::Next) << f;
        EXPECT_EQ(r.lastSequence, static_cast<std::uint32_t>(6 + f));
        EXPECT_EQ(r.lastTimestampNs, at(f - 1));
        EXPECT_TRUE(r.accepted());
    }
}

TEST(HalFrameOrder, AGapCountsTheMissingNumbersButNotTheSkippedOnes)
{
    FrameOrderCheck check;
    (void)check.check(10, at(0), 0);
    FrameOrderResult r = check.check(14, at(4), 0);
    EXPECT_EQ(r.order, FrameOrder::Gap);
    EXPECT_EQ(r.missing, 3u);
    EXPECT_TRUE(r.accepted());
    // Two frames released unseen for a newer one are no gap...
    EXPECT_EQ(check.check(17, at(7), 2).order, FrameOrder::Next);
    // ...but a third missing one is.
    r = check.check(21, at(11), 2);
    EXPECT_EQ(r.order, FrameOrder::Gap);
    EXPECT_EQ(r.missing, 1u);
}

TEST(HalFrameOrder, AFrameDeliveredTwiceIsADuplicateAndDiscarded)
{
    FrameOrderCheck check;
    (void)check.check(1, at(1), 0);
    const FrameOrderResult r = check.check(1, at(1), 0);
    EXPECT_EQ(r.order, FrameOrder::Duplicate);
    EXPECT_FALSE(r.accepted());
    EXPECT_EQ(check.check(2, at(2), 0).order, FrameOrder::Next);  // the reference did not move
}

TEST(HalFrameOrder, AnOldFrameAfterANewerOneIsBackwardsAndDiscarded)
{
    FrameOrderCheck check;
    (void)check.check(1, at(1), 0);
    (void)check.check(2, at(2), 0);
    FrameOrderResult r = check.check(1, at(1) + 5, 0);  // an old capture, delivered late
    EXPECT_EQ(r.order, FrameOrder::Backwards);
    EXPECT_FALSE(r.accepted());
    EXPECT_EQ(r.lastSequence, 2u);
    EXPECT_EQ(r.lastTimestampNs, at(2));
    // The same timestamp with another number is not after it either.
    EXPECT_EQ(check.check(3, at(2), 0).order, FrameOrder::Backwards);
    // The next frame in time follows frame 2, with no gap.
    EXPECT_EQ(check.check(3, at(3), 0).order, FrameOrder::Next);
}

TEST(HalFrameOrder, AClockThatWentBackIsARestartAfterThreeFrames)
{
    FrameOrderCheck check;
    (void)check.check(100, at(100), 0);
    EXPECT_EQ(check.check(101, at(1), 0).order, FrameOrder::Backwards);
    EXPECT_EQ(check.check(102, at(2), 0).order, FrameOrder::Backwards);
    const FrameOrderResult r = check.check(103, at(3), 0);
    EXPECT_EQ(r.order, FrameOrder::Restart);
    EXPECT_TRUE(r.accepted());
    EXPECT_EQ(check.check(104, at(4), 0).order, FrameOrder::Next);
}

TEST(HalFrameOrder, OldFramesOutOfOrderAmongThemselvesNeverRestart)
{
    FrameOrderCheck check;
    (void)check.check(100, at(100), 0);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(check.check(50 - i, at(50 - i), 0).order, FrameOrder::Backwards) << i;
}

TEST(HalFrameOrder, ACountThatRepeatsOrGoesBackInLaterFramesIsRenumbered)
{
    FrameOrderCheck check;
    (void)check.check(500, at(0), 0);
    EXPECT_EQ(check.check(500, at(1), 0).order, FrameOrder::Renumbered);  // a driver that does not count
    EXPECT_EQ(check.check(0, at(2), 0).order, FrameOrder::Renumbered);    // one that started again
    EXPECT_EQ(check.check(1, at(3), 0).order, FrameOrder::Next);
}

TEST(HalFrameOrder, TheCounterMayWrap)
{
    FrameOrderCheck check;
    (void)check.check(0xffffffffu, at(0), 0);
    EXPECT_EQ(check.check(0, at(1), 0).order, FrameOrder::Next);
    const FrameOrderResult r = check.check(3, at(4), 0);
    EXPECT_EQ(r.order, FrameOrder::Gap);
    EXPECT_EQ(r.missing, 2u);
}

TEST(HalFrameOrder, ResetMakesTheNextFrameFirst)
{
    FrameOrderCheck check;
    (void)check.check(9, at(9), 0);
    check.reset();
    EXPECT_EQ(check.check(0, at(0), 0).order, FrameOrder::First);
    EXPECT_STREQ(frameOrderName(FrameOrder::Backwards), "backwards");
}

TEST(HalSequenceGaps, OnlyForwardStepsCountAndMoveTheReference)
{
    SequenceGaps gaps;
    EXPECT_EQ(gaps.next(10), 0u);
    EXPECT_EQ(gaps.next(11), 0u);
    EXPECT_EQ(gaps.next(11), 0u);  // repeated
    EXPECT_EQ(gaps.next(9), 0u);   // older
    EXPECT_EQ(gaps.next(12), 0u);  // follows 11: nothing was dropped
    EXPECT_EQ(gaps.next(16), 3u);
    gaps.reset();
    EXPECT_EQ(gaps.next(0), 0u);
}

}  // namespace
