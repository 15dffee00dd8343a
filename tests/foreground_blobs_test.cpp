// Groups of foreground columns and the mask scores of re-acquisition.
#include "eigentrack/foreground_blobs.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "eigentrack/background_model.hpp"

namespace eigentrack {
namespace {

constexpr int kW = 40, kH = 30;

struct Map {
    std::vector<std::uint8_t> pixels = std::vector<std::uint8_t>(kW * kH, 0);
    void box(int x0, int x1, int y0, int y1, std::uint8_t value = kForegroundOne)
    {
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) pixels[y * kW + x] = value;
    }
    ImageView<const std::uint8_t> view() const { return ImageView<const std::uint8_t>(pixels.data(), kW, kH); }
};

TEST(ForegroundBlobs, TwoPeopleComeLargestFirstWithTheirBoxAndCentre)
{
    Map fg;
    fg.box(2, 5, 10, 25);    // 4 × 16 = 64
    fg.box(20, 27, 5, 28);   // 8 × 24 = 192
    ForegroundBlob blobs[4];
    ASSERT_EQ(findForegroundBlobs(fg.view(), 2, 1, 10, blobs, 4), 2);
    EXPECT_EQ(blobs[0].x0, 20);
    EXPECT_EQ(blobs[0].x1, 27);
    EXPECT_EQ(blobs[0].top, 5);
    EXPECT_EQ(blobs[0].bottom, 28);
    EXPECT_EQ(blobs[0].pixels, 192);
    EXPECT_DOUBLE_EQ(blobs[0].centre, 23.5);
    EXPECT_DOUBLE_EQ(blobs[0].fill(), 1.0);
    EXPECT_EQ(blobs[1].x0, 2);
    EXPECT_EQ(blobs[1].pixels, 64);
}

TEST(ForegroundBlobs, AGapUpToMaxGapIsBridgedAndAWiderOneSplits)
{
    Map fg;
    fg.box(2, 5, 10, 25);
    fg.box(8, 11, 10, 25);  // two empty columns between
    ForegroundBlob blobs[4];
    ASSERT_EQ(findForegroundBlobs(fg.view(), 2, 2, 10, blobs, 4), 1);
    EXPECT_EQ(blobs[0].x0, 2);
    EXPECT_EQ(blobs[0].x1, 11);
    EXPECT_EQ(blobs[0].pixels, 128);
    EXPECT_DOUBLE_EQ(blobs[0].fill(), 128.0 / (10 * 16));
    EXPECT_EQ(findForegroundBlobs(fg.view(), 2, 1, 10, blobs, 4), 2);
}

TEST(ForegroundBlobs, SmallGroupsThinColumnsAndBackgroundDoNotCount)
{
    Map fg;
    fg.box(2, 3, 2, 3);                             // 4 pixels: below minPixels
    fg.box(10, 10, 0, 29, kForegroundOne / 2 - 1);  // mostly background
    fg.box(35, 35, 5, 5);                           // one pixel in its column: below minColumnPixels
    ForegroundBlob blobs[4];
    EXPECT_EQ(findForegroundBlobs(fg.view(), 2, 1, 10, blobs, 4), 0);
}

// A person who stood still since the first frame is partly unknown (never
// seen without them): the blob reaches down to their feet all the same.
TEST(ForegroundBlobs, UnknownPixelsBelongToTheBlob)
{
    Map fg;
    fg.box(10, 14, 5, 15);                      // the moving upper body
    fg.box(11, 13, 16, 27, kForegroundUnknown);  // still legs
    ForegroundBlob blobs[2];
    ASSERT_EQ(findForegroundBlobs(fg.view(), 2, 1, 10, blobs, 2), 1);
    EXPECT_EQ(blobs[0].top, 5);
    EXPECT_EQ(blobs[0].bottom, 27);
    EXPECT_EQ(blobs[0].pixels, 55 + 36);
    Map mask;
    mask.box(10, 14, 5, 27);
    EXPECT_EQ(coveredBlobPixels(fg.view(), mask.view(), blobs[0]), 91);
    EXPECT_EQ(maskMismatch(fg.view(), mask.view()), 5 * 23 - 55 - 36);  // the body's pixels beside the legs
}

TEST(ForegroundBlobs, OnlyTheLargestFitTheCapacity)
{
    Map fg;
    fg.box(1, 2, 0, 9);    // 20
    fg.box(6, 8, 0, 9);    // 30
    fg.box(12, 15, 0, 9);  // 40
    fg.box(20, 20, 0, 9);  // 10
    ForegroundBlob blobs[2];
    ASSERT_EQ(findForegroundBlobs(fg.view(), 2, 1, 5, blobs, 2), 2);
    EXPECT_EQ(blobs[0].pixels, 40);
    EXPECT_EQ(blobs[1].pixels, 30);
    EXPECT_EQ(findForegroundBlobs(fg.view(), 2, 1, 5, blobs, 0), 0);
}

TEST(ForegroundBlobs, TopAndBottomNeedTwoPixelsInARow)
{
    Map fg;
    fg.box(10, 14, 8, 20);
    fg.box(12, 12, 3, 3);   // a lone pixel above: noise
    fg.box(11, 12, 24, 24); // two pixels below: a foot
    ForegroundBlob blobs[1];
    ASSERT_EQ(findForegroundBlobs(fg.view(), 1, 1, 10, blobs, 1), 1);
    EXPECT_EQ(blobs[0].top, 8);
    EXPECT_EQ(blobs[0].bottom, 24);
}

TEST(ForegroundBlobs, MismatchCountsKnownDisagreeingPixelsOutsideIgnoredColumns)
{
    Map fg, mask;
    fg.box(10, 19, 0, 9);    // 100 foreground
    mask.box(15, 24, 0, 9);  // 100 body, 50 of them on the foreground
    EXPECT_EQ(maskMismatch(fg.view(), mask.view()), 100);
    fg.box(0, 4, 0, 0, kForegroundUnknown);  // unknown pixels never count...
    mask.box(0, 4, 0, 0);                    // ...even under the body
    EXPECT_EQ(maskMismatch(fg.view(), mask.view()), 100);
    bool ignore[kW] = {};
    for (int x = 20; x < 25; ++x) ignore[x] = true;  // the body's part over background
    EXPECT_EQ(maskMismatch(fg.view(), mask.view(), ignore), 50);
}

TEST(ForegroundBlobs, AMasksFillIsTheShareOfItsBox)
{
    Map mask;
    EXPECT_EQ(measureMask(mask.view()).fill(), 0.0);
    mask.box(10, 19, 0, 9);
    EXPECT_DOUBLE_EQ(measureMask(mask.view()).fill(), 1.0);
    mask.box(30, 39, 20, 29);  // a second square: two of the 30 × 30 box
    EXPECT_DOUBLE_EQ(measureMask(mask.view()).fill(), 200.0 / 900.0);
}

}  // namespace
}  // namespace eigentrack
