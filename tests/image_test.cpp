#include "eigentrack/image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace eigentrack;

namespace {

// A w × h float image holding f(x, y), stored with some row padding so that
// stride handling is exercised.
struct FloatImage {
    std::vector<float> pixels;
    ImageView<float> view;
    template <typename F>
    FloatImage(int w, int h, F f) : pixels(static_cast<std::size_t>((w + 3) * h), -999.0f), view(nullptr, w, h, w + 3)
    {
        view.data = pixels.data();
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) view.at(x, y) = static_cast<float>(f(x, y));
    }
};

float ramp(float x, float y)
{
    return 3.0f * x - 2.0f * y + 7.0f;
}

}  // namespace

TEST(ImageView, IndexesRowsByStrideAndConvertsToConst)
{
    std::vector<int> pixels(4 * 3);
    for (int i = 0; i < 12; ++i) pixels[i] = i;
    ImageView<int> view(pixels.data(), 3, 3, 4);
    EXPECT_EQ(view.at(2, 1), 6);
    EXPECT_EQ(view.row(2)[1], 9);
    EXPECT_TRUE(view.contains(2, 2));
    EXPECT_FALSE(view.contains(3, 0));
    EXPECT_FALSE(view.contains(0, -1));
    EXPECT_EQ(view.pixelCount(), 9u);
    ImageView<const int> readOnly = view;
    view.at(1, 1) = 42;
    EXPECT_EQ(readOnly.at(1, 1), 42);
    EXPECT_EQ(readOnly.stride, 4);
    EXPECT_TRUE(ImageView<const int>().empty());
}

TEST(ImageBuffer, ResizeWithinCapacity)
{
    static ImageBuffer<std::uint8_t, 100> buffer;
    ASSERT_TRUE(buffer.resize(20, 5).isOk());
    EXPECT_EQ(buffer.view().width, 20);
    EXPECT_EQ(buffer.view().stride, 20);
    buffer.fill(9);
    buffer.at(19, 4) = 1;
    EXPECT_EQ(buffer.view().at(19, 4), 1);
    EXPECT_EQ(buffer.view().at(0, 0), 9);
}

TEST(ImageBuffer, OverflowNamesTheCapacity)
{
    static ImageBuffer<float, kMaxImagePixels> frame;
    ASSERT_TRUE(frame.resize(kMaxImageWidth, kMaxImageHeight).isOk());
    Status s = frame.resize(641, 480);
    EXPECT_EQ(s.code(), -ERANGE);
    EXPECT_STREQ(s.message(), "image of 641 x 480 = 307680 pixels exceeds the buffer capacity kMaxImagePixels = 307200 pixels");
    EXPECT_EQ(frame.width(), kMaxImageWidth);  // unchanged by the failed resize

    static ImageBuffer<std::uint8_t, 100> small;
    s = small.resize(11, 10);
    EXPECT_EQ(s.code(), -ERANGE);
    EXPECT_NE(std::strstr(s.message(), "MaxPixels = 100"), nullptr) << s.message();
    // 65536² overflows 32 bits; must still be refused.
    EXPECT_EQ(small.resize(65536, 65536).code(), -ERANGE);
    EXPECT_EQ(small.resize(-1, 3).code(), -EINVAL);
}

TEST(SampleBilinear, ExactOnALinearRamp)
{
    FloatImage image(8, 6, [](int x, int y) { return ramp(x, y); });
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 7.0f), v(0.0f, 5.0f);
    for (int i = 0; i < 200; ++i) {
        const float x = u(rng), y = v(rng);
        EXPECT_NEAR(sampleBilinear(image.view, x, y), ramp(x, y), 1e-4f) << x << ", " << y;
    }
    // Pixel centres are at integers.
    EXPECT_EQ(sampleBilinear(image.view, 3.0f, 2.0f), image.view.at(3, 2));
    EXPECT_EQ(sampleBilinear(image.view, 7.0f, 5.0f), image.view.at(7, 5));
}

TEST(SampleBilinear, BlendsTheFourNeighbours)
{
    FloatImage image(2, 2, [](int x, int y) { return x == 1 && y == 1 ? 100.0f : 0.0f; });
    EXPECT_FLOAT_EQ(sampleBilinear(image.view, 0.5f, 0.5f), 25.0f);
    EXPECT_FLOAT_EQ(sampleBilinear(image.view, 0.25f, 1.0f), 25.0f);
    EXPECT_FLOAT_EQ(sampleBilinear(image.view, 0.75f, 0.5f), 37.5f);
}

TEST(SampleBilinear, ClampsToTheBorderOutside)
{
    FloatImage image(8, 6, [](int x, int y) { return ramp(x, y); });
    EXPECT_FLOAT_EQ(sampleBilinear(image.view, -5.0f, 2.0f), ramp(0, 2));
    EXPECT_FLOAT_EQ(sampleBilinear(image.view, 100.0f, 2.5f), ramp(7, 2.5f));
    EXPECT_FLOAT_EQ(sampleBilinear(image.view, 3.0f, -0.5f), ramp(3, 0));
    EXPECT_FLOAT_EQ(sampleBilinear(image.view, 3.0f, 1e9f), ramp(3, 5));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_FLOAT_EQ(sampleBilinear(image.view, nan, nan), ramp(0, 0));
    // A one-pixel image is one value everywhere.
    FloatImage dot(1, 1, [](int, int) { return 5.0f; });
    EXPECT_FLOAT_EQ(sampleBilinear(dot.view, 0.3f, -2.0f), 5.0f);
}

TEST(SampleWithGradient, ExactOnALinearRampUpToTheMargin)
{
    FloatImage image(9, 7, [](int x, int y) { return ramp(x, y); });
    const float points[][2] = {{1.0f, 1.0f}, {7.0f, 5.0f}, {6.999f, 4.2f}, {3.5f, 2.25f}, {1.0f, 5.0f}, {4.0f, 3.0f}};
    for (const auto &p : points) {
        float value = 0, gx = 0, gy = 0;
        ASSERT_TRUE(sampleWithGradient(image.view, p[0], p[1], value, gx, gy)) << p[0] << ", " << p[1];
        EXPECT_NEAR(value, ramp(p[0], p[1]), 1e-4f);
        EXPECT_NEAR(gx, 3.0f, 1e-5f);
        EXPECT_NEAR(gy, -2.0f, 1e-5f);
    }
}

TEST(SampleWithGradient, IsTheCentralDifferenceOfTheBilinearInterpolant)
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> grey(0.0f, 255.0f);
    FloatImage image(12, 10, [&](int, int) { return grey(rng); });
    std::uniform_real_distribution<float> u(1.0f, 10.0f), v(1.0f, 8.0f);
    for (int i = 0; i < 500; ++i) {
        const float x = u(rng), y = v(rng);
        float value = 0, gx = 0, gy = 0;
        ASSERT_TRUE(sampleWithGradient(image.view, x, y, value, gx, gy));
        EXPECT_NEAR(value, sampleBilinear(image.view, x, y), 1e-3f);
        EXPECT_NEAR(gx, 0.5f * (sampleBilinear(image.view, x + 1, y) - sampleBilinear(image.view, x - 1, y)), 1e-3f);
        EXPECT_NEAR(gy, 0.5f * (sampleBilinear(image.view, x, y + 1) - sampleBilinear(image.view, x, y - 1)), 1e-3f);
    }
}

TEST(SampleWithGradient, ContinuousAcrossPixelEdges)
{
    // The derivative of x² sampled at integers is 2x; interpolated, it stays 2u.
    FloatImage image(10, 6, [](int x, int) { return static_cast<float>(x * x); });
    for (float u : {2.0f, 5.0f, 7.5f, 8.0f}) {
        float value = 0, gx = 0, gy = 0;
        ASSERT_TRUE(sampleWithGradient(image.view, u - 1e-3f, 2.0f, value, gx, gy));
        const float before = gx;
        ASSERT_TRUE(sampleWithGradient(image.view, u, 2.0f, value, gx, gy));
        EXPECT_NEAR(gx, 2.0f * u, 1e-4f);
        EXPECT_NEAR(before, gx, 3e-3f);
        EXPECT_EQ(gy, 0.0f);
    }
}

TEST(SampleWithGradient, FalseOutsideTheValidAreaAndOutputsUntouched)
{
    FloatImage image(9, 7, [](int x, int y) { return ramp(x, y); });
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float outside[][2] = {{0.999f, 3.0f}, {7.001f, 3.0f}, {3.0f, 0.5f}, {3.0f, 5.0001f},
                                {-40.0f, -40.0f}, {nan, 3.0f},  {3.0f, nan}};
    for (const auto &p : outside) {
        float value = -1, gx = -1, gy = -1;
        EXPECT_FALSE(sampleWithGradient(image.view, p[0], p[1], value, gx, gy)) << p[0] << ", " << p[1];
        EXPECT_EQ(value, -1);
        EXPECT_EQ(gx, -1);
        EXPECT_EQ(gy, -1);
    }
    // Too narrow for a one-pixel margin plus a cell.
    FloatImage narrow(3, 7, [](int x, int y) { return ramp(x, y); });
    float value = 0, gx = 0, gy = 0;
    EXPECT_FALSE(sampleWithGradient(narrow.view, 1.0f, 3.0f, value, gx, gy));
}

TEST(GradientMagnitudeSquared, RampInsideZeroOnTheBorder)
{
    FloatImage image(6, 5, [](int x, int y) { return ramp(x, y); });
    std::vector<float> out(30, -1.0f);
    ImageView<float> magnitude(out.data(), 6, 5);
    ASSERT_TRUE(gradientMagnitudeSquared(image.view, magnitude).isOk());
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 6; ++x) {
            const bool border = x == 0 || y == 0 || x == 5 || y == 4;
            EXPECT_FLOAT_EQ(magnitude.at(x, y), border ? 0.0f : 13.0f) << x << ", " << y;
        }
    ImageView<float> wrongSize(out.data(), 5, 5);
    Status s = gradientMagnitudeSquared(image.view, wrongSize);
    EXPECT_EQ(s.code(), -EINVAL);
    EXPECT_STREQ(s.message(), "gradientMagnitudeSquared: destination is 5 x 5, source 6 x 5");
}
