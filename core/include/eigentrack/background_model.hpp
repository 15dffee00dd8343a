#pragma once
// Background model of a static camera and the foreground maps it yields: the
// absolute cue that keeps the gradient tracker from drifting. The background
// is learnt from the pixels the body does not cover (from the first frame
// on, given the initial pose), so no empty-scene frame is needed.

#include <cstdint>

#include "eigentrack/body_model.hpp"
#include "eigentrack/capacity.hpp"
#include "eigentrack/image.hpp"
#include "eigentrack/pyramid.hpp"

namespace eigentrack {

// Foreground probability per pixel as 0..kForegroundOne; kForegroundUnknown
// where the background has not been seen yet (under the body since the first
// frame, or vacated by it too recently to be trusted).
inline constexpr std::uint8_t kForegroundOne = 250;
inline constexpr std::uint8_t kForegroundUnknown = 255;

class BackgroundModel {
public:
    // The model in fixed point: grey level × kScale, kUnseen where the
    // background has not been learnt.
    static constexpr std::uint16_t kUnseen = 0xFFFF;
    static constexpr float kScale = 128.0f;

    Status reset(int width, int height);
    int width() const { return width_; }
    int height() const { return height_; }

    // Learns the whole frame outside the mask at once (the first frame,
    // whose pose is given).
    void initialize(const ImageView<const float> &frame, const ImageView<const std::uint8_t> &mask);
    // Blends the frame into the model wherever mask is 0 and the pixel is
    // still: a pixel enters only after it has changed by less than
    // stillGrey for stillFrames frames in a row, so the leading edge of a
    // moving person that the mask missed never becomes background; a known
    // pixel is blended at `rate` whenever it is still.
    void update(const ImageView<const float> &frame, const ImageView<const std::uint8_t> &mask, float rate,
                float stillGrey, int stillFrames);
    // Per-pixel foreground probability: 0 below `low` grey levels of
    // difference from the background, 1 above `high`, linear between.
    void foreground(const ImageView<const float> &frame, float low, float high, const ImageView<std::uint8_t> &out) const;
    // Robust σ of the frame's difference from the background over known
    // pixels (mostly background, so mostly sensor noise), from a histogram
    // of every `stride`-th pixel.
    float noiseSigma(const ImageView<const float> &frame, int stride = 3) const;
    // The camera's exposure relative to the model's: the median over known
    // pixels outside `mask` (every `stride`-th, where the model is brighter
    // than 16 grey levels and the frame is not saturated) of frame ÷ model,
    // from a histogram of log ratios between ½ and 2. 0 when fewer than
    // kMinExposurePixels pixels count or the median lies outside ½..2.
    static constexpr int kMinExposurePixels = 200;
    float exposureRatio(const ImageView<const float> &frame, const ImageView<const std::uint8_t> &mask,
                        int stride = 3) const;
    ImageView<const std::uint16_t> mean() const { return ImageView<const std::uint16_t>(mean_, width_, height_); }

private:
    int width_ = 0;
    int height_ = 0;
    std::uint16_t mean_[kMaxImagePixels];
    std::uint8_t last_[kMaxImagePixels];   // the previous frame, rounded
    std::uint8_t still_[kMaxImagePixels];  // frames in a row without change
};

// Foreground maps for every pyramid level: level 0 from BackgroundModel,
// each coarser level the 2×2 average of the finer (unknown where all four
// are unknown), with the pixel-centre mapping of Pyramid.
class ForegroundPyramid {
public:
    Status build(const BackgroundModel &background, const ImageView<const float> &frame, int levels, float low,
                 float high);
    int levelCount() const { return levelCount_; }
    // Known level-0 pixels that are foreground (probability ≥ ½).
    long foregroundPixels() const { return foregroundPixels_; }
    ImageView<const std::uint8_t> level(int k) const
    {
        return ImageView<const std::uint8_t>(storage_ + offsets_[k], widths_[k], heights_[k]);
    }

private:
    int levelCount_ = 0;
    long foregroundPixels_ = 0;
    int widths_[kMaxPyramidLevels] = {};
    int heights_[kMaxPyramidLevels] = {};
    std::size_t offsets_[kMaxPyramidLevels] = {};
    std::uint8_t storage_[Pyramid::storageFloats()];
};

// Foreground probability at (u, v) by bilinear interpolation; false when a
// tap is outside the image, or unknown and no unknownValue is given
// (unknownValue ≥ 0 stands in for unknown taps).
bool sampleForeground(const ImageView<const std::uint8_t> &map, float u, float v, float &probability,
                      float unknownValue = -1.0f);

// Marks (255) every pixel within marginPx of the projected body; the rest 0.
void rasterizeBodyMask(const BodyModel &body, float marginPx, ImageView<std::uint8_t> mask);

}  // namespace eigentrack
