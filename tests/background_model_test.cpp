#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "eigentrack/background_model.hpp"

using namespace eigentrack;

namespace {

constexpr std::uint16_t kUnseen = BackgroundModel::kUnseen;
constexpr float kScale = BackgroundModel::kScale;

// The model's per-pixel rules written plainly, with a branch per decision:
// the vectorised BackgroundModel must give exactly these numbers.
struct ReferenceBackground {
    int width = 0, height = 0;
    std::vector<std::uint16_t> mean;
    std::vector<std::uint8_t> last, still;

    void initialize(const std::vector<float> &frame, const std::vector<std::uint8_t> &mask)
    {
        const std::size_t n = frame.size();
        mean.assign(n, kUnseen);
        last.assign(n, 0);
        still.assign(n, 0);
        for (std::size_t i = 0; i < n; ++i) {
            last[i] = static_cast<std::uint8_t>(std::clamp(frame[i] + 0.5f, 0.0f, 255.0f));
            mean[i] = mask[i] ? kUnseen : static_cast<std::uint16_t>(std::lround(frame[i] * kScale));
        }
    }

    void update(const std::vector<float> &frame, const std::vector<std::uint8_t> &mask, float rate, float stillGrey,
                int stillFrames)
    {
        const int needed = std::clamp(stillFrames, 1, 255);
        for (std::size_t i = 0; i < frame.size(); ++i) {
            const float v = frame[i];
            const bool unchanged = std::fabs(v - last[i]) < stillGrey;
            still[i] = unchanged ? static_cast<std::uint8_t>(std::min(still[i] + 1, 255)) : 0;
            last[i] = static_cast<std::uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
            if (mask[i] || still[i] < (mean[i] == kUnseen ? needed : 1)) continue;
            const float scaled = v * kScale;
            const float blended = mean[i] == kUnseen ? scaled : mean[i] + rate * (scaled - mean[i]);
            mean[i] = static_cast<std::uint16_t>(std::min(blended + 0.5f, 65534.0f));
        }
    }

    std::uint8_t foreground(float v, std::size_t i, float low, float high) const
    {
        if (mean[i] == kUnseen) return kForegroundUnknown;
        const float gain = kForegroundOne / std::max(high - low, 1e-3f);
        const float d = std::fabs(v - mean[i] * (1.0f / kScale)) - low;
        return static_cast<std::uint8_t>(std::clamp(d * gain, 0.0f, static_cast<float>(kForegroundOne)));
    }
};

// A scene that moves: a still background with noise, a few pixels that
// flicker, and a block (the "person") that walks across and is masked.
struct MovingScene {
    int width, height;
    std::mt19937 random{12345};
    std::vector<float> background;

    MovingScene(int w, int h) : width(w), height(h), background(static_cast<std::size_t>(w) * h)
    {
        std::uniform_real_distribution<float> grey(0.0f, 255.0f);
        for (float &g : background) g = grey(random);
    }

    void frame(int t, std::vector<float> &pixels, std::vector<std::uint8_t> &mask)
    {
        pixels.resize(background.size());
        mask.assign(background.size(), 0);
        std::normal_distribution<float> noise(0.0f, 1.5f);
        std::uniform_real_distribution<float> grey(0.0f, 255.0f);
        std::uniform_int_distribution<int> coin(0, 19);
        const int x0 = (t * 3) % width, x1 = std::min(width, x0 + width / 4);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * width + x;
                // Presmoothed luma: within [0, 255], any fraction.
                float v = std::clamp(background[i] + noise(random), 0.0f, 255.0f);
                const bool person = x >= x0 && x < x1 && y >= height / 4;
                if (person || coin(random) == 0) v = grey(random);
                pixels[i] = v;
                // The mask lags the person by a column, so that its leading
                // edge is unmasked foreground; a few stray mask pixels too.
                if ((x >= x0 + 1 && x < x1 && y >= height / 4) || coin(random) == 1) mask[i] = 255;
            }
    }
};

// Each coarser foreground level by the plain rule: the rounded mean of the
// known taps of its 2 × 2 block (clamped at the border), unknown if none is.
std::vector<std::uint8_t> referenceCoarse(const ImageView<const std::uint8_t> &fine, int width, int height)
{
    std::vector<std::uint8_t> coarse(static_cast<std::size_t>(width) * height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            int sum = 0, known = 0;
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const std::uint8_t t =
                        fine.at(std::min(2 * x + dx, fine.width - 1), std::min(2 * y + dy, fine.height - 1));
                    if (t == kForegroundUnknown) continue;
                    sum += t;
                    ++known;
                }
            coarse[static_cast<std::size_t>(y) * width + x] =
                known ? static_cast<std::uint8_t>((sum + known / 2) / known) : kForegroundUnknown;
        }
    return coarse;
}

void expectSamePyramid(const BackgroundModel &model, const std::vector<float> &pixels, int step)
{
    auto pyramid = std::make_unique<ForegroundPyramid>();
    const ImageView<const float> frame(pixels.data(), model.width(), model.height());
    ASSERT_TRUE(pyramid->build(model, frame, kMaxPyramidLevels, 2.0f, 10.0f).isOk());
    for (int k = 1; k < pyramid->levelCount(); ++k) {
        const ImageView<const std::uint8_t> level = pyramid->level(k);
        const std::vector<std::uint8_t> expected = referenceCoarse(pyramid->level(k - 1), level.width, level.height);
        int differing = 0;
        for (int y = 0; y < level.height; ++y)
            for (int x = 0; x < level.width; ++x)
                differing += level.at(x, y) != expected[static_cast<std::size_t>(y) * level.width + x];
        EXPECT_EQ(differing, 0) << "step " << step << ", level " << k;
    }
}

void expectSameModel(const BackgroundModel &model, const ReferenceBackground &reference, int step)
{
    const ImageView<const std::uint16_t> mean = model.mean();
    int differing = 0;
    for (int y = 0; y < model.height(); ++y)
        for (int x = 0; x < model.width(); ++x)
            differing += mean.at(x, y) != reference.mean[static_cast<std::size_t>(y) * model.width() + x];
    EXPECT_EQ(differing, 0) << "step " << step;
}

struct Changes {
    long learnt = 0;   // unseen pixels that entered the model
    long blended = 0;  // known pixels whose mean moved
};

Changes runAgainstReference(int width, int height, float rate, float stillGrey, int stillFrames)
{
    auto model = std::make_unique<BackgroundModel>();
    EXPECT_TRUE(model->reset(width, height).isOk());
    ReferenceBackground reference;
    MovingScene scene(width, height);
    std::vector<float> pixels;
    std::vector<std::uint8_t> mask;
    scene.frame(0, pixels, mask);
    model->initialize(ImageView<const float>(pixels.data(), width, height),
                      ImageView<const std::uint8_t>(mask.data(), width, height));
    reference.initialize(pixels, mask);
    expectSameModel(*model, reference, 0);
    std::vector<std::uint8_t> out(pixels.size());
    Changes changes;
    for (int t = 1; t <= 12; ++t) {
        const std::vector<std::uint16_t> before = reference.mean;
        scene.frame(t, pixels, mask);
        model->update(ImageView<const float>(pixels.data(), width, height),
                      ImageView<const std::uint8_t>(mask.data(), width, height), rate, stillGrey, stillFrames);
        reference.update(pixels, mask, rate, stillGrey, stillFrames);
        expectSameModel(*model, reference, t);
        for (std::size_t i = 0; i < before.size(); ++i) {
            changes.learnt += before[i] == kUnseen && reference.mean[i] != kUnseen;
            changes.blended += before[i] != kUnseen && reference.mean[i] != before[i];
        }
        // The foreground of a fresh frame, at two gains, and its coarser levels.
        scene.frame(t + 100, pixels, mask);
        expectSamePyramid(*model, pixels, t);
        for (const float low : {0.0f, 6.0f}) {
            const float high = low + (low > 0 ? 12.0f : 0.5f);
            model->foreground(ImageView<const float>(pixels.data(), width, height), low, high,
                              ImageView<std::uint8_t>(out.data(), width, height));
            int differing = 0;
            for (std::size_t i = 0; i < out.size(); ++i)
                differing += out[i] != reference.foreground(pixels[i], i, low, high);
            EXPECT_EQ(differing, 0) << "step " << t << ", low " << low;
        }
    }
    return changes;
}

}  // namespace

TEST(BackgroundModel, UpdateAndForegroundEqualThePlainRules)
{
    // The scene exercises both rules: unseen pixels entering, known ones blending.
    const Changes changes = runAgainstReference(320, 240, 0.05f, 4.0f, 3);
    EXPECT_GT(changes.learnt, 1000);
    EXPECT_GT(changes.blended, 10000);
}

TEST(BackgroundModel, UpdateEqualsThePlainRulesAtOddSizesAndSettings)
{
    // Widths that leave a partial vector at the end of every row.
    const Changes odd = runAgainstReference(37, 23, 0.3f, 2.5f, 1);
    EXPECT_GT(odd.learnt, 0);
    EXPECT_GT(odd.blended, 0);
    runAgainstReference(1, 5, 1.0f, 8.0f, 2);
    // Rate 0 and more still frames than the counter holds: nothing changes.
    const Changes frozen = runAgainstReference(17, 3, 0.0f, 4.0f, 300);
    EXPECT_EQ(frozen.learnt, 0);
    EXPECT_EQ(frozen.blended, 0);
}

TEST(BackgroundModel, AVacatedPixelEntersAfterStillFramesThenBlends)
{
    auto model = std::make_unique<BackgroundModel>();
    ASSERT_TRUE(model->reset(2, 1).isOk());
    float pixels[2] = {100.0f, 50.0f};
    const std::uint8_t covered[2] = {0, 255}, uncovered[2] = {0, 0};
    const ImageView<const float> frame(pixels, 2, 1);
    model->initialize(frame, ImageView<const std::uint8_t>(covered, 2, 1));
    EXPECT_EQ(model->mean().at(0, 0), 100 * 128);
    EXPECT_EQ(model->mean().at(1, 0), kUnseen);
    // Uncovered but still for only 1, then 2 frames: not yet trusted.
    model->update(frame, ImageView<const std::uint8_t>(uncovered, 2, 1), 0.5f, 4.0f, 3);
    model->update(frame, ImageView<const std::uint8_t>(uncovered, 2, 1), 0.5f, 4.0f, 3);
    EXPECT_EQ(model->mean().at(1, 0), kUnseen);
    model->update(frame, ImageView<const std::uint8_t>(uncovered, 2, 1), 0.5f, 4.0f, 3);
    EXPECT_EQ(model->mean().at(1, 0), 50 * 128);
    // A known pixel moves half way to a still new value.
    pixels[0] = 102.0f;
    model->update(frame, ImageView<const std::uint8_t>(uncovered, 2, 1), 0.5f, 4.0f, 3);
    EXPECT_EQ(model->mean().at(0, 0), 101 * 128);
    // Under the mask nothing is learnt, still or not.
    pixels[0] = 104.0f;
    const std::uint8_t both[2] = {255, 255};
    model->update(frame, ImageView<const std::uint8_t>(both, 2, 1), 0.5f, 4.0f, 3);
    EXPECT_EQ(model->mean().at(0, 0), 101 * 128);
    EXPECT_EQ(model->mean().at(1, 0), 50 * 128);
}

// ---------------------------------------------------------------------------
// The exposure ratio.

namespace {

struct ExposureScene {
    static constexpr int kW = 160, kH = 120;
    std::vector<float> background = std::vector<float>(kW * kH);
    std::vector<std::uint8_t> noMask = std::vector<std::uint8_t>(kW * kH, 0);
    std::unique_ptr<BackgroundModel> model = std::make_unique<BackgroundModel>();

    ExposureScene()
    {
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> grey(30.0f, 200.0f);
        for (float &g : background) g = grey(rng);
        EXPECT_TRUE(model->reset(kW, kH).isOk());
        model->initialize(ImageView<const float>(background.data(), kW, kH),
                          ImageView<const std::uint8_t>(noMask.data(), kW, kH));
    }
    // The background at `gain` with Gaussian noise of sigma grey levels.
    std::vector<float> frame(float gain, float sigma) const
    {
        std::mt19937 rng(11);
        std::normal_distribution<float> noise(0.0f, sigma);
        std::vector<float> out(background.size());
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::clamp(gain * background[i] + noise(rng), 0.0f, 255.0f);
        return out;
    }
    float ratio(const std::vector<float> &f, const std::vector<std::uint8_t> &mask) const
    {
        return model->exposureRatio(ImageView<const float>(f.data(), kW, kH),
                                    ImageView<const std::uint8_t>(mask.data(), kW, kH));
    }
};

}  // namespace

TEST(BackgroundExposure, MeasuresTheGainOfTheWholeFrame)
{
    ExposureScene scene;
    for (float gain : {0.6f, 0.83f, 1.0f, 1.17f, 1.5f})
        EXPECT_NEAR(scene.ratio(scene.frame(gain, 2.0f), scene.noMask), gain, 0.004f * gain) << gain;
    // Unchanged exposure, sensor noise only: well inside the tracker's
    // dead band of ±0.5 %.
    EXPECT_NEAR(scene.ratio(scene.frame(1.0f, 2.0f), scene.noMask), 1.0f, 0.001f);
}

TEST(BackgroundExposure, IgnoresTheMaskedBodyAndAnOccluderOnAThirdOfTheImage)
{
    ExposureScene scene;
    std::vector<float> frame = scene.frame(1.2f, 2.0f);
    std::vector<std::uint8_t> mask(frame.size(), 0);
    // A bright body under the mask, and a dark panel over the left third
    // that the mask does not cover.
    for (int y = 20; y < 100; ++y)
        for (int x = 70; x < 100; ++x) {
            frame[static_cast<std::size_t>(y) * ExposureScene::kW + x] = 250.0f;
            mask[static_cast<std::size_t>(y) * ExposureScene::kW + x] = 255;
        }
    for (int y = 0; y < ExposureScene::kH; ++y)
        for (int x = 0; x < ExposureScene::kW / 3; ++x) frame[static_cast<std::size_t>(y) * ExposureScene::kW + x] = 40.0f;
    EXPECT_NEAR(scene.ratio(frame, mask), 1.2f, 0.03f);
}

TEST(BackgroundExposure, TooFewUsablePixelsOrAGainBeyondTwoGiveZero)
{
    ExposureScene scene;
    // Everything masked: nothing to compare.
    const std::vector<std::uint8_t> all(scene.background.size(), 255);
    EXPECT_EQ(scene.ratio(scene.frame(1.1f, 2.0f), all), 0.0f);
    // A saturated frame: no pixel counts.
    EXPECT_EQ(scene.ratio(std::vector<float>(scene.background.size(), 255.0f), scene.noMask), 0.0f);
    // Beyond ½..2 the ratio is not measured.
    EXPECT_EQ(scene.ratio(scene.frame(0.3f, 0.0f), scene.noMask), 0.0f);
    // A model that has seen nothing.
    auto empty = std::make_unique<BackgroundModel>();
    ASSERT_TRUE(empty->reset(ExposureScene::kW, ExposureScene::kH).isOk());
    const std::vector<float> f = scene.frame(1.0f, 0.0f);
    EXPECT_EQ(empty->exposureRatio(ImageView<const float>(f.data(), ExposureScene::kW, ExposureScene::kH),
                                   ImageView<const std::uint8_t>(scene.noMask.data(), ExposureScene::kW,
                                                                 ExposureScene::kH)),
              0.0f);
}
