// Luma from packed formats, and the lock-free queue between a camera
// library's thread and the tracker's.
#include "eigentrack/hal/luma_conversion.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "eigentrack/hal/spsc_queue.hpp"

using namespace eigentrack;
using namespace eigentrack::hal;

namespace {

TEST(HalLumaConversion, YuyvAndUyvyKeepTheYSamples)
{
    // 2 x 2 pixels, stride 6 (2 bytes of padding per row).
    const std::uint8_t yuyv[] = {10, 128, 20, 129, 0, 0, 30, 127, 40, 126, 0, 0};
    const std::uint8_t uyvy[] = {128, 10, 129, 20, 0, 0, 127, 30, 126, 40, 0, 0};
    std::uint8_t out[4] = {};
    extractLuma(PackedFormat::Yuyv, yuyv, 6, ImageView<std::uint8_t>(out, 2, 2));
    EXPECT_EQ(std::vector<int>(out, out + 4), (std::vector<int>{10, 20, 30, 40}));
    extractLuma(PackedFormat::Uyvy, uyvy, 6, ImageView<std::uint8_t>(out, 2, 2));
    EXPECT_EQ(std::vector<int>(out, out + 4), (std::vector<int>{10, 20, 30, 40}));
}

TEST(HalLumaConversion, RgbIsBt601FullRangeInEitherByteOrder)
{
    // White, red, green, blue: 255, 76.245→76, 149.685→150, 29.07→29.
    const std::uint8_t rgb[] = {255, 255, 255, 255, 0, 0, 0, 255, 0, 0, 0, 255};
    const std::uint8_t bgr[] = {255, 255, 255, 0, 0, 255, 0, 255, 0, 255, 0, 0};
    std::uint8_t out[4] = {};
    extractLuma(PackedFormat::Rgb24, rgb, 12, ImageView<std::uint8_t>(out, 4, 1));
    EXPECT_EQ(std::vector<int>(out, out + 4), (std::vector<int>{255, 76, 150, 29}));
    extractLuma(PackedFormat::Bgr24, bgr, 12, ImageView<std::uint8_t>(out, 4, 1));
    EXPECT_EQ(std::vector<int>(out, out + 4), (std::vector<int>{255, 76, 150, 29}));
}

TEST(HalSpscQueue, HoldsCapacityMinusOneAndRefusesWhenFull)
{
    SpscQueue<int, 4> queue;
    EXPECT_EQ(queue.capacity(), 3u);
    EXPECT_TRUE(queue.push(1));
    EXPECT_TRUE(queue.push(2));
    EXPECT_TRUE(queue.push(3));
    EXPECT_FALSE(queue.push(4));
    int v = 0;
    EXPECT_TRUE(queue.pop(v));
    EXPECT_EQ(v, 1);
    EXPECT_TRUE(queue.push(4));
    for (int expected : {2, 3, 4}) {
        EXPECT_TRUE(queue.pop(v));
        EXPECT_EQ(v, expected);
    }
    EXPECT_FALSE(queue.pop(v));
    EXPECT_TRUE(queue.empty());
}

TEST(HalSpscQueue, AProducerThreadHandsOverEveryValueInOrder)
{
    SpscQueue<int, 8> queue;
    constexpr int kCount = 100000;
    std::thread producer([&] {
        for (int i = 0; i < kCount;)
            if (queue.push(i)) ++i;
    });
    int expected = 0, v = 0;
    while (expected < kCount)
        if (queue.pop(v)) {
            ASSERT_EQ(v, expected);
            ++expected;
        }
    producer.join();
    EXPECT_TRUE(queue.empty());
}

}  // namespace
