#include "eigentrack/pyramid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <vector>

using namespace eigentrack;

namespace {

struct Luma {
    std::vector<std::uint8_t> pixels;
    ImageView<const std::uint8_t> view;
    Luma(int w, int h, const std::function<int(int, int)> &f) : pixels(static_cast<std::size_t>(w) * h)
    {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) pixels[static_cast<std::size_t>(y) * w + x] = static_cast<std::uint8_t>(f(x, y));
        view = ImageView<const std::uint8_t>(pixels.data(), w, h);
    }
};

// Pyramids are large (they hold their pixels inline): keep them off the stack.
std::unique_ptr<Pyramid> makePyramid()
{
    return std::make_unique<Pyramid>();
}

// Every level-k pixel whose centre maps to level-0 position (u0, v0) holds
// ax·u0 + ay·v0, except within `margin` level-k pixels of the border.
void expectRampPreserved(const Pyramid &pyramid, float ax, float ay, int margin)
{
    for (int k = 0; k < pyramid.levelCount(); ++k) {
        const ImageView<const float> level = pyramid.level(k);
        int checked = 0;
        for (int j = margin; j < level.height - margin; ++j)
            for (int i = margin; i < level.width - margin; ++i) {
                const float u0 = Pyramid::fromLevel(static_cast<float>(i), k);
                const float v0 = Pyramid::fromLevel(static_cast<float>(j), k);
                ASSERT_NEAR(level.at(i, j), ax * u0 + ay * v0, 1e-3f) << "level " << k << " pixel " << i << ", " << j;
                ++checked;
            }
        EXPECT_GT(checked, 0) << "level " << k;
    }
}

}  // namespace

TEST(Pyramid, LevelSizesRoundOddSizesUp)
{
    static_assert(Pyramid::levelExtent(321, 0) == 321);
    static_assert(Pyramid::levelExtent(321, 1) == 161);
    static_assert(Pyramid::levelExtent(321, 3) == 41);
    Luma luma(321, 241, [](int, int) { return 0; });
    auto pyramid = makePyramid();
    ASSERT_TRUE(pyramid->build(luma.view, 4).isOk());
    ASSERT_EQ(pyramid->levelCount(), 4);
    const int widths[] = {321, 161, 81, 41};
    const int heights[] = {241, 121, 61, 31};
    for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(pyramid->level(k).width, widths[k]);
        EXPECT_EQ(pyramid->level(k).height, heights[k]);
        EXPECT_EQ(pyramid->level(k).stride, widths[k]);
    }
}

TEST(Pyramid, CentreMappingMatchesCameraScaled)
{
    // u' = s·(u + 0.5) − 0.5 with s = 2^-k, as Camera::scaled.
    EXPECT_FLOAT_EQ(Pyramid::toLevel(0.5f, 1), 0.0f);
    EXPECT_FLOAT_EQ(Pyramid::toLevel(-0.5f, 2), -0.5f);
    EXPECT_FLOAT_EQ(Pyramid::toLevel(10.0f, 2), 0.25f * 10.5f - 0.5f);
    EXPECT_FLOAT_EQ(Pyramid::fromLevel(Pyramid::toLevel(37.25f, 3), 3), 37.25f);
    // One level at a time composes to k levels at once.
    EXPECT_FLOAT_EQ(Pyramid::toLevel(Pyramid::toLevel(13.0f, 1), 1), Pyramid::toLevel(13.0f, 2));
}

TEST(Pyramid, ConstantImageStaysConstant)
{
    Luma luma(37, 23, [](int, int) { return 77; });
    auto pyramid = makePyramid();
    for (float sigma : {0.0f, 0.8f, 2.0f}) {
        ASSERT_TRUE(pyramid->build(luma.view, 4, sigma).isOk());
        for (int k = 0; k < 4; ++k) {
            const ImageView<const float> level = pyramid->level(k);
            for (int y = 0; y < level.height; ++y)
                for (int x = 0; x < level.width; ++x)
                    ASSERT_NEAR(level.at(x, y), 77.0f, 1e-4f) << "sigma " << sigma << " level " << k;
        }
    }
}

TEST(Pyramid, RampStaysTheSameRampUnderTheCentreMapping)
{
    auto pyramid = makePyramid();
    // Odd width: the last level-1 centre falls half a pixel past level 0's edge.
    Luma horizontal(255, 96, [](int x, int) { return x; });
    ASSERT_TRUE(pyramid->build(horizontal.view, 4).isOk());
    expectRampPreserved(*pyramid, 1.0f, 0.0f, 4);

    Luma vertical(96, 255, [](int, int y) { return y; });
    ASSERT_TRUE(pyramid->build(vertical.view, 4).isOk());
    expectRampPreserved(*pyramid, 0.0f, 1.0f, 4);

    Luma diagonal(128, 127, [](int x, int y) { return x + y; });
    ASSERT_TRUE(pyramid->build(diagonal.view, 4, 1.0f).isOk());
    expectRampPreserved(*pyramid, 1.0f, 1.0f, 5);
}

TEST(Pyramid, BilinearSampleAtAMappedPointMatchesLevelZero)
{
    Luma luma(255, 120, [](int x, int y) { return x / 2 + y; });  // not linear at pixel scale in x
    auto pyramid = makePyramid();
    ASSERT_TRUE(pyramid->build(luma.view, 3).isOk());
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(30.0f, 220.0f), v(30.0f, 90.0f);
    for (int i = 0; i < 200; ++i) {
        const float u0 = u(rng), v0 = v(rng);
        const float expected = 0.5f * u0 - 0.25f + v0;  // mean of the floor(x/2) staircase
        for (int k = 1; k < 3; ++k) {
            const float value = sampleBilinear(pyramid->level(k), Pyramid::toLevel(u0, k), Pyramid::toLevel(v0, k));
            EXPECT_NEAR(value, expected, 0.5f) << "level " << k << " at " << u0 << ", " << v0;
        }
    }
}

TEST(Pyramid, DecimationKernelIsTheSixTapBinomial)
{
    // An impulse at level-0 pixel (10, 10): level-1 pixel i takes level-0
    // pixels 2i−2 … 2i+3 with weights 1 5 10 10 5 1 (/32 per axis).
    Luma luma(32, 32, [](int x, int y) { return x == 10 && y == 10 ? 255 : 0; });
    auto pyramid = makePyramid();
    ASSERT_TRUE(pyramid->build(luma.view, 2).isOk());
    const ImageView<const float> level1 = pyramid->level(1);
    EXPECT_FLOAT_EQ(level1.at(5, 5), 255.0f * 10 * 10 / 1024);
    EXPECT_FLOAT_EQ(level1.at(4, 5), 255.0f * 5 * 10 / 1024);
    EXPECT_FLOAT_EQ(level1.at(4, 4), 255.0f * 5 * 5 / 1024);
    EXPECT_FLOAT_EQ(level1.at(6, 5), 255.0f * 1 * 10 / 1024);  // taps 10..15: pixel 10 is the first
    EXPECT_FLOAT_EQ(level1.at(3, 5), 0.0f);                    // taps 4..9
    EXPECT_FLOAT_EQ(level1.at(7, 5), 0.0f);                    // taps 12..17
}

TEST(Pyramid, PresmoothingIsANormalisedGaussian)
{
    Luma luma(21, 21, [](int x, int y) { return x == 10 && y == 10 ? 255 : 0; });
    auto pyramid = makePyramid();
    ASSERT_TRUE(pyramid->build(luma.view, 1, 1.0f).isOk());
    const double sum = 1 + 2 * (std::exp(-0.5) + std::exp(-2.0) + std::exp(-4.5));  // radius 3σ
    const ImageView<const float> level0 = pyramid->level(0);
    EXPECT_NEAR(level0.at(10, 10), 255.0 / (sum * sum), 1e-4);
    EXPECT_NEAR(level0.at(11, 10), 255.0 * std::exp(-0.5) / (sum * sum), 1e-4);
    EXPECT_NEAR(level0.at(13, 13), 255.0 * std::exp(-9.0) / (sum * sum), 1e-5);
    EXPECT_EQ(level0.at(14, 10), 0.0f);  // beyond the radius
}

TEST(Pyramid, ReadsAStridedView)
{
    std::vector<std::uint8_t> pixels(20 * 8, 200);  // 16 × 8 inside rows of 20
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x) pixels[y * 20 + x] = static_cast<std::uint8_t>(x + 10 * y);
    auto pyramid = makePyramid();
    ASSERT_TRUE(pyramid->build(ImageView<const std::uint8_t>(pixels.data(), 16, 8, 20), 2).isOk());
    EXPECT_EQ(pyramid->level(0).at(15, 7), 85.0f);
    EXPECT_EQ(pyramid->level(1).width, 8);
    EXPECT_FLOAT_EQ(pyramid->level(1).at(3, 2), 6.5f + 10 * 4.5f);  // centre (6.5, 4.5) at level 0
}

TEST(Pyramid, MemoryIsBoundedByTheLargestFrame)
{
    EXPECT_EQ(Pyramid::storageFloats(), 640u * 480 + 320 * 240 + 160 * 120 + 80 * 60);
    auto pyramid = makePyramid();
    EXPECT_GE(pyramid->memoryBytes(), Pyramid::kBytes);
    EXPECT_LE(pyramid->memoryBytes(), Pyramid::kBytes + 256);
    EXPECT_LT(pyramid->memoryBytes(), 1700u * 1000);
    // The largest frame fits with every level.
    Luma luma(kMaxImageWidth, kMaxImageHeight, [](int x, int y) { return (x ^ y) & 255; });
    ASSERT_TRUE(pyramid->build(luma.view, kMaxPyramidLevels, 1.0f).isOk());
    EXPECT_EQ(pyramid->level(kMaxPyramidLevels - 1).width, 80);
}

TEST(Pyramid, RefusesWhatDoesNotFitNamingTheCapacity)
{
    auto pyramid = makePyramid();
    Luma small(8, 8, [](int, int) { return 1; });
    Status s = pyramid->build(small.view, 5);
    EXPECT_EQ(s.code(), -ERANGE);
    EXPECT_STREQ(s.message(), "pyramid of 5 levels requested (1 to kMaxPyramidLevels = 4)");
    EXPECT_EQ(pyramid->levelCount(), 0);
    EXPECT_EQ(pyramid->build(small.view, 0).code(), -ERANGE);

    Luma wide(641, 2, [](int, int) { return 1; });
    s = pyramid->build(wide.view, 1);
    EXPECT_EQ(s.code(), -ERANGE);
    EXPECT_STREQ(s.message(), "pyramid: image width 641 exceeds kMaxImageWidth = 640");
    Luma tall(2, 481, [](int, int) { return 1; });
    s = pyramid->build(tall.view, 1);
    EXPECT_STREQ(s.message(), "pyramid: image height 481 exceeds kMaxImageHeight = 480");

    s = pyramid->build(small.view, 1, 2.5f);
    EXPECT_EQ(s.code(), -ERANGE);
    EXPECT_NE(std::strstr(s.message(), "kMaxPresmoothSigma = 2"), nullptr) << s.message();
    EXPECT_FALSE(pyramid->build(small.view, 1, std::nanf("")).isOk());
    EXPECT_EQ(pyramid->build(ImageView<const std::uint8_t>(), 1).code(), -EINVAL);
}
