#pragma once
// Gaussian image pyramid of a luma frame, in one fixed buffer.
//
// Level sizes: w_{k+1} = (w_k + 1) / 2, h_{k+1} = (h_k + 1) / 2 (integer
// division, so odd sizes round up: 321 → 161 → 81 → 41).
//
// Pixel centres: pixel i of level k+1 lies exactly between pixels 2i and
// 2i+1 of level k, i.e. u_{k+1} = 0.5·(u_k + 0.5) − 0.5 and, over k levels,
// u_k = 2^-k·(u_0 + 0.5) − 0.5 — the mapping of Camera::scaled(2^-k). A
// projected point therefore samples the same scene point at every level.
//
// Level k+1 is level k blurred with the binomial [1 4 6 4 1]/16 and decimated
// by averaging the two level-k pixels that straddle each level-(k+1) centre
// (the "2× decimation" that respects the centre mapping above; plain
// pick-every-other-pixel would shift each level by half a pixel). Together,
// per axis, that is one 6-tap binomial [1 5 10 10 5 1]/32, symmetric about
// the new centre, so a linear ramp stays exactly the same ramp. Borders are
// handled by clamping, which bends ramps within about 3·2^k level-0 pixels of
// the edge.

#include <cstddef>
#include <cstdint>

#include "eigentrack/capacity.hpp"
#include "eigentrack/image.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

// Width (or height) of level k of a level-0 extent (also Pyramid::levelExtent;
// these two are free functions so that the class can size its own buffer).
constexpr int pyramidLevelExtent(int extent0, int level)
{
    for (int k = 0; k < level; ++k) extent0 = (extent0 + 1) / 2;
    return extent0;
}

// Floats of every level together, for the largest frame.
constexpr std::size_t pyramidStorageFloats()
{
    std::size_t n = 0;
    for (int k = 0; k < kMaxPyramidBuildLevels; ++k)
        n += static_cast<std::size_t>(pyramidLevelExtent(kMaxImageWidth, k)) *
             static_cast<std::size_t>(pyramidLevelExtent(kMaxImageHeight, k));
    return n;
}

class Pyramid {
public:
    static constexpr int levelExtent(int extent0, int level) { return pyramidLevelExtent(extent0, level); }
    static constexpr std::size_t storageFloats() { return pyramidStorageFloats(); }
    // Pixel coordinate at level k of a level-0 coordinate, and back.
    static constexpr float toLevel(float u0, int level)
    {
        const float s = 1.0f / static_cast<float>(1 << level);
        return s * (u0 + 0.5f) - 0.5f;
    }
    static constexpr float fromLevel(float uk, int level)
    {
        return static_cast<float>(1 << level) * (uk + 0.5f) - 0.5f;
    }

    // The level-0 presmoothing is for sensor noise only: a wider blur is what
    // the coarser levels are for. Kernel radius = ceil(3σ).
    static constexpr int kMaxPresmoothRadius = 6;
    static constexpr float kMaxPresmoothSigma = kMaxPresmoothRadius / 3.0f;

    // Builds `levels` levels (1..kMaxPyramidBuildLevels) from an 8-bit luma frame
    // of at most kMaxImageWidth × kMaxImageHeight. presmoothSigma > 0 blurs
    // level 0 with a separable Gaussian of that σ (pixels, ≤ kMaxPresmoothSigma).
    // On failure the pyramid is left empty.
    Status build(const ImageView<const std::uint8_t> &luma, int levels, float presmoothSigma = 0.0f);

    int levelCount() const { return levelCount_; }
    // Multiplies every pixel of every level by factor (levels are linear in
    // the frame, so this is the pyramid of the scaled frame).
    void scale(float factor);
    // Level k (0 ≤ k < levelCount()), grey levels 0..255 as float.
    ImageView<const float> level(int k) const
    {
        return ImageView<const float>(storage_ + offsets_[k], widths_[k], heights_[k]);
    }

    // The band-pass sample of level k at the level-0 point (u0, v0):
    // level k minus `weight` × level k + kBandPassLevelOffset at the same
    // scene point, about mid-grey (+ weight·128), with its gradient in
    // level-k pixels. With weight 1 it is a difference of Gaussians: what
    // varies slowly over the image (shading, a light that moves, an offset
    // or a linear ramp of brightness, which the binomial levels keep exactly)
    // cancels, texture stays. False, outputs untouched, where either level
    // cannot be sampled (sampleWithGradient) or the coarser one was not built.
    bool sampleBandPass(int level, float u0, float v0, float weight, float &value, float &gx, float &gy) const;

    // A Pyramid holds all its pixels inline (make it static or a member of a
    // static object): kBytes is its pixel buffers, memoryBytes() everything.
    static constexpr std::size_t kBytes = pyramidStorageFloats() * sizeof(float) +
                                          (kMaxImageWidth + 2 * kMaxPresmoothRadius) * sizeof(float) +
                                          (2 * kMaxPresmoothRadius + 1) * kMaxImageWidth * sizeof(float);
    std::size_t memoryBytes() const { return sizeof(*this); }

private:
    static constexpr int kRowPad = kMaxPresmoothRadius;  // ≥ 3, the decimation's reach

    void presmoothLevel0(const ImageView<const std::uint8_t> &luma, float sigma);
    void convertLevel0(const ImageView<const std::uint8_t> &luma);
    void downsample(int k);

    int levelCount_ = 0;
    int widths_[kMaxPyramidBuildLevels] = {};
    int heights_[kMaxPyramidBuildLevels] = {};
    std::size_t offsets_[kMaxPyramidBuildLevels] = {};
    float storage_[pyramidStorageFloats()];
    float row_[kMaxImageWidth + 2 * kRowPad];  // one padded row of the separable filters
    float ring_[(2 * kMaxPresmoothRadius + 1) * kMaxImageWidth];  // presmoothed rows awaiting the vertical taps
};

}  // namespace eigentrack
