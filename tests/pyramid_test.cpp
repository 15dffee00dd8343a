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
    // The tracked levels, and the band-pass' two below them.
    static_assert(kMaxPyramidBuildLevels == 6);
    EXPECT_EQ(Pyramid::storageFloats(), 640u * 480 + 320 * 240 + 160 * 120 + 80 * 60 + 40 * 30 + 20 * 15);
    auto pyramid = makePyramid();
    EXPECT_GE(pyramid->memoryBytes(), Pyramid::kBytes);
    EXPECT_LE(pyramid->memoryBytes(), Pyramid::kBytes + 256);
    EXPECT_LT(pyramid->memoryBytes(), 1700u * 1000);
    // The largest frame fits with every level.
    Luma luma(kMaxImageWidth, kMaxImageHeight, [](int x, int y) { return (x ^ y) & 255; });
    ASSERT_TRUE(pyramid->build(luma.view, kMaxPyramidBuildLevels, 1.0f).isOk());
    EXPECT_EQ(pyramid->level(kMaxPyramidLevels - 1).width, 80);
    EXPECT_EQ(pyramid->level(kMaxPyramidBuildLevels - 1).width, 20);
}

TEST(Pyramid, RefusesWhatDoesNotFitNamingTheCapacity)
{
    auto pyramid = makePyramid();
    Luma small(8, 8, [](int, int) { return 1; });
    Status s = pyramid->build(small.view, 7);
    EXPECT_EQ(s.code(), -ERANGE);
    EXPECT_STREQ(s.message(), "pyramid of 7 levels requested (1 to kMaxPyramidBuildLevels = 6)");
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

namespace {

// A texture with detail at every scale: hashed pixels.
int texture(int x, int y)
{
    unsigned h = static_cast<unsigned>(x) * 73856093u ^ static_cast<unsigned>(y) * 19349663u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    return 40 + static_cast<int>((h >> 15) % 120);
}

}  // namespace

// Light that adds a brightness offset and a linear ramp (a shade that
// varies slowly over the image) leaves the band-pass samples alone: the
// binomial levels keep a ramp exactly, so level k and level k + 2 carry the
// same ramp at the same scene point, and it cancels.
TEST(PyramidBandPass, IgnoresAnAddedBrightnessRamp)
{
    const int w = 160, h = 120;
    Luma plain(w, h, [](int x, int y) { return texture(x, y); });
    Luma lit(w, h, [](int x, int y) { return texture(x, y) + 20 + x / 4 + y / 8; });
    auto a = makePyramid(), b = makePyramid();
    ASSERT_TRUE(a->build(plain.view, 2 + kBandPassLevelOffset).isOk());
    ASSERT_TRUE(b->build(lit.view, 2 + kBandPassLevelOffset).isOk());
    int compared = 0;
    for (int level = 0; level < 2; ++level)
        for (float v0 = 20.3f; v0 < h - 20; v0 += 7.1f)
            for (float u0 = 20.7f; u0 < w - 20; u0 += 6.3f) {
                float va, gxa, gya, vb, gxb, gyb;
                ASSERT_TRUE(a->sampleBandPass(level, u0, v0, 1.0f, va, gxa, gya));
                ASSERT_TRUE(b->sampleBandPass(level, u0, v0, 1.0f, vb, gxb, gyb));
                // x / 4 and y / 8 are steps of 1 grey level, not a ramp:
                // they leave up to a grey level of step edges behind.
                EXPECT_NEAR(vb, va, 1.0f) << "level " << level << " at " << u0 << ", " << v0;
                ++compared;
            }
    EXPECT_GT(compared, 300);
    // On the raw levels the offset is all there.
    float raw, gx, gy;
    ASSERT_TRUE(sampleWithGradient(b->level(0), 80.0f, 60.0f, raw, gx, gy));
    float plainRaw;
    ASSERT_TRUE(sampleWithGradient(a->level(0), 80.0f, 60.0f, plainRaw, gx, gy));
    EXPECT_GT(raw - plainRaw, 30.0f);
}

// On a ramp (2 grey levels per pixel across, 1 down) level k's gradient
// is the ramp's slope per level-k pixel, 2^k times the level-0 one; the
// coarser level's, per its own pixel, is 2^offset times more, and the
// band-pass takes it per level-k pixel: with weight 1 the two cancel, with
// weight ½ half remains. The value stays the ramp's mean grey shift.
TEST(PyramidBandPass, TakesTheCoarseGradientPerFinePixel)
{
    Luma ramp(100, 60, [](int x, int y) { return 2 * x + y; });
    auto pyramid = makePyramid();
    ASSERT_TRUE(pyramid->build(ramp.view, 2 + kBandPassLevelOffset).isOk());
    int checked = 0;
    for (int level = 0; level < 2; ++level) {
        const float scale = static_cast<float>(1 << level);
        for (float u0 : {30.3f, 45.5f, 61.75f})
            for (float v0 : {24.2f, 33.6f}) {
                float v, gx, gy, raw, rx, ry;
                ASSERT_TRUE(sampleWithGradient(pyramid->level(level), Pyramid::toLevel(u0, level),
                                               Pyramid::toLevel(v0, level), raw, rx, ry));
                EXPECT_NEAR(rx, 2.0f * scale, 1e-3f);
                EXPECT_NEAR(ry, 1.0f * scale, 1e-3f);
                ASSERT_TRUE(pyramid->sampleBandPass(level, u0, v0, 1.0f, v, gx, gy));
                EXPECT_NEAR(v, 128.0f, 1e-3f);
                EXPECT_NEAR(gx, 0.0f, 1e-3f);
                EXPECT_NEAR(gy, 0.0f, 1e-3f);
                ASSERT_TRUE(pyramid->sampleBandPass(level, u0, v0, 0.5f, v, gx, gy));
                EXPECT_NEAR(v, 0.5f * raw + 64.0f, 1e-3f);
                EXPECT_NEAR(gx, 1.0f * scale, 1e-3f);
                EXPECT_NEAR(gy, 0.5f * scale, 1e-3f);
                ++checked;
            }
    }
    EXPECT_EQ(checked, 12);
}

TEST(PyramidBandPass, WeightZeroIsTheLevelItselfAndMissingLevelsRefuse)
{
    Luma luma(160, 120, [](int x, int y) { return texture(x, y); });
    auto pyramid = makePyramid();
    ASSERT_TRUE(pyramid->build(luma.view, 3).isOk());
    float v, gx, gy, raw, rx, ry;
    ASSERT_TRUE(pyramid->sampleBandPass(0, 50.5f, 40.25f, 0.0f, v, gx, gy));
    ASSERT_TRUE(sampleWithGradient(pyramid->level(0), 50.5f, 40.25f, raw, rx, ry));
    EXPECT_FLOAT_EQ(v, raw);
    EXPECT_FLOAT_EQ(gx, rx);
    EXPECT_FLOAT_EQ(gy, ry);
    // Level 1 needs level 3, which was not built; outputs stay untouched.
    v = -1.0f;
    EXPECT_FALSE(pyramid->sampleBandPass(1, 50.5f, 40.25f, 1.0f, v, gx, gy));
    EXPECT_EQ(v, -1.0f);
    EXPECT_FALSE(pyramid->sampleBandPass(-1, 50.5f, 40.25f, 1.0f, v, gx, gy));
    // Near the border the coarse level cannot be sampled.
    EXPECT_FALSE(pyramid->sampleBandPass(0, 2.0f, 40.25f, 1.0f, v, gx, gy));
}

TEST(Pyramid, ScalingTheLevelsIsThePyramidOfTheScaledFrame)
{
    Luma frame(97, 61, [](int x, int y) { return texture(x, y) / 2; });
    Luma doubled(97, 61, [](int x, int y) { return 2 * (texture(x, y) / 2); });
    auto a = makePyramid(), b = makePyramid();
    ASSERT_TRUE(a->build(frame.view, 4, 0.7f).isOk());
    ASSERT_TRUE(b->build(doubled.view, 4, 0.7f).isOk());
    a->scale(2.0f);
    for (int k = 0; k < 4; ++k)
        for (int y = 0; y < a->level(k).height; ++y)
            for (int x = 0; x < a->level(k).width; ++x)
                ASSERT_NEAR(a->level(k).at(x, y), b->level(k).at(x, y), 1e-3f) << "level " << k << " at " << x << ", " << y;
}
