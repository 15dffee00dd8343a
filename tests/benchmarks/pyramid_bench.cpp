// Per-frame image costs of the tracker: building the pyramid of a frame and
// sampling value + gradient at every feature point (1500 at 320 × 240).

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "eigentrack/pyramid.hpp"

using namespace eigentrack;

namespace {

Pyramid gPyramid;

std::vector<std::uint8_t> noiseFrame(int width, int height)
{
    std::mt19937 rng(5);
    std::vector<std::uint8_t> pixels(static_cast<std::size_t>(width) * height);
    for (auto &p : pixels) p = static_cast<std::uint8_t>(rng());
    return pixels;
}

void BM_PyramidBuild(benchmark::State &state)
{
    const int width = static_cast<int>(state.range(0));
    const int height = width * 3 / 4;
    const float sigma = static_cast<float>(state.range(1)) / 10.0f;
    const std::vector<std::uint8_t> pixels = noiseFrame(width, height);
    const ImageView<const std::uint8_t> luma(pixels.data(), width, height);
    for (auto _ : state) {
        Status s = gPyramid.build(luma, 3, sigma);
        benchmark::DoNotOptimize(s);
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * width * height);
}
BENCHMARK(BM_PyramidBuild)->Args({320, 0})->Args({640, 0})->Args({320, 10})->Unit(benchmark::kMicrosecond);

void BM_SampleWithGradient1500(benchmark::State &state)
{
    const std::vector<std::uint8_t> pixels = noiseFrame(320, 240);
    (void)gPyramid.build(ImageView<const std::uint8_t>(pixels.data(), 320, 240), 3);
    const ImageView<const float> level = gPyramid.level(0);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(1.0f, 318.0f), v(1.0f, 238.0f);
    std::vector<float> us(1500), vs(1500);
    for (int i = 0; i < 1500; ++i) {
        us[i] = u(rng);
        vs[i] = v(rng);
    }
    for (auto _ : state) {
        float sum = 0;
        for (int i = 0; i < 1500; ++i) {
            float value, gx, gy;
            if (sampleWithGradient(level, us[i], vs[i], value, gx, gy)) sum += value + gx + gy;
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(state.iterations() * 1500);
}
BENCHMARK(BM_SampleWithGradient1500)->Unit(benchmark::kMicrosecond);

void BM_SampleBilinear1500(benchmark::State &state)
{
    const std::vector<std::uint8_t> pixels = noiseFrame(320, 240);
    (void)gPyramid.build(ImageView<const std::uint8_t>(pixels.data(), 320, 240), 3);
    const ImageView<const float> level = gPyramid.level(0);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(-2.0f, 321.0f), v(-2.0f, 241.0f);
    std::vector<float> us(1500), vs(1500);
    for (int i = 0; i < 1500; ++i) {
        us[i] = u(rng);
        vs[i] = v(rng);
    }
    for (auto _ : state) {
        float sum = 0;
        for (int i = 0; i < 1500; ++i) sum += sampleBilinear(level, us[i], vs[i]);
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(state.iterations() * 1500);
}
BENCHMARK(BM_SampleBilinear1500)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
