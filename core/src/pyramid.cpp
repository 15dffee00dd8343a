#include "eigentrack/pyramid.hpp"

#include <algorithm>
#include <cmath>

namespace eigentrack {

namespace {

int clampIndex(int i, int n)
{
    return i < 0 ? 0 : (i >= n ? n - 1 : i);
}

// Repeats the first and last of n values `pad` times beyond either end.
void padByClamping(float *values, int n, int pad)
{
    for (int i = 1; i <= pad; ++i) {
        values[-i] = values[0];
        values[n - 1 + i] = values[n - 1];
    }
}

// Separable Gaussian of radius R (weights[0..R], symmetric) of an 8-bit
// image into a tight float image, borders clamped. Each input row is
// converted once and filtered along the row into a ring of the last 2R+1
// rows, which the vertical taps then combine; R is a template parameter so
// that the taps unroll and every output pixel is written once.
template <int R>
void gaussianBlur(const ImageView<const std::uint8_t> &in, const float *weights, float *__restrict out,
                  float *__restrict padded, float *__restrict ring)
{
    const int w = in.width;
    const int h = in.height;
    constexpr int kRing = 2 * R + 1;
    int filtered = 0;  // input rows filtered into the ring so far
    for (int y = 0; y < h; ++y) {
        const int last = y + R < h ? y + R : h - 1;
        for (; filtered <= last; ++filtered) {
            const std::uint8_t *src = in.row(filtered);
            for (int x = 0; x < w; ++x) padded[x] = static_cast<float>(src[x]);
            padByClamping(padded, w, R);
            float *dst = ring + static_cast<std::size_t>(filtered % kRing) * w;
            for (int x = 0; x < w; ++x) {
                float acc = weights[0] * padded[x];
                for (int i = 1; i <= R; ++i) acc += weights[i] * (padded[x - i] + padded[x + i]);
                dst[x] = acc;
            }
        }
        // Clamped rows y−R … y+R are distinct modulo 2R+1: all in the ring.
        const float *rows[kRing];
        for (int i = -R; i <= R; ++i) rows[i + R] = ring + static_cast<std::size_t>(clampIndex(y + i, h) % kRing) * w;
        float *outRow = out + static_cast<std::size_t>(y) * w;
        for (int x = 0; x < w; ++x) {
            float acc = weights[0] * rows[R][x];
            for (int i = 1; i <= R; ++i) acc += weights[i] * (rows[R - i][x] + rows[R + i][x]);
            outRow[x] = acc;
        }
    }
}

}  // namespace

Status Pyramid::build(const ImageView<const std::uint8_t> &luma, int levels, float presmoothSigma)
{
    levelCount_ = 0;
    if (levels < 1 || levels > kMaxPyramidBuildLevels)
        return Status::error(ERANGE, "pyramid of %d levels requested (1 to kMaxPyramidBuildLevels = %d)", levels,
                             kMaxPyramidBuildLevels);
    if (luma.empty()) return Status::error(EINVAL, "pyramid: empty input image (%d x %d)", luma.width, luma.height);
    if (luma.width > kMaxImageWidth)
        return Status::error(ERANGE, "pyramid: image width %d exceeds kMaxImageWidth = %d", luma.width,
                             kMaxImageWidth);
    if (luma.height > kMaxImageHeight)
        return Status::error(ERANGE, "pyramid: image height %d exceeds kMaxImageHeight = %d", luma.height,
                             kMaxImageHeight);
    if (!(presmoothSigma >= 0.0f && presmoothSigma <= kMaxPresmoothSigma))
        return Status::error(ERANGE, "pyramid: presmoothing sigma %g outside 0 to kMaxPresmoothSigma = %g",
                             static_cast<double>(presmoothSigma), static_cast<double>(kMaxPresmoothSigma));

    std::size_t offset = 0;
    for (int k = 0; k < levels; ++k) {
        widths_[k] = Pyramid::levelExtent(luma.width, k);
        heights_[k] = Pyramid::levelExtent(luma.height, k);
        offsets_[k] = offset;
        offset += static_cast<std::size_t>(widths_[k]) * static_cast<std::size_t>(heights_[k]);
    }
    if (presmoothSigma > 0.0f)
        presmoothLevel0(luma, presmoothSigma);
    else
        convertLevel0(luma);
    for (int k = 0; k + 1 < levels; ++k) downsample(k);
    levelCount_ = levels;
    return Status::ok();
}

void Pyramid::scale(float factor)
{
    if (levelCount_ == 0) return;
    const std::size_t n = offsets_[levelCount_ - 1] +
                          static_cast<std::size_t>(widths_[levelCount_ - 1]) * heights_[levelCount_ - 1];
    for (std::size_t i = 0; i < n; ++i) storage_[i] *= factor;
}

bool Pyramid::sampleBandPass(int level, float u0, float v0, float weight, float &value, float &gx, float &gy) const
{
    const int coarse = level + kBandPassLevelOffset;
    if (level < 0 || coarse >= levelCount_) return false;
    float fine, fineX, fineY, smooth, smoothX, smoothY;
    if (!sampleWithGradient(this->level(level), toLevel(u0, level), toLevel(v0, level), fine, fineX, fineY) ||
        !sampleWithGradient(this->level(coarse), toLevel(u0, coarse), toLevel(v0, coarse), smooth, smoothX, smoothY))
        return false;
    // A level-k pixel is 2^-offset pixels of the coarser level.
    constexpr float kScale = 1.0f / static_cast<float>(1 << kBandPassLevelOffset);
    value = fine - weight * (smooth - 128.0f);
    gx = fineX - weight * kScale * smoothX;
    gy = fineY - weight * kScale * smoothY;
    return true;
}

void Pyramid::convertLevel0(const ImageView<const std::uint8_t> &luma)
{
    const int w = widths_[0];
    float *out = storage_;
    for (int y = 0; y < heights_[0]; ++y, out += w) {
        const std::uint8_t *in = luma.row(y);
        for (int x = 0; x < w; ++x) out[x] = static_cast<float>(in[x]);
    }
}

void Pyramid::presmoothLevel0(const ImageView<const std::uint8_t> &luma, float sigma)
{
    // build() passes 0 < sigma <= kMaxPresmoothSigma; at least one tap on
    // each side, so that every weight the blur reads is set.
    const int radius = std::clamp(static_cast<int>(std::ceil(3.0f * sigma)), 1, kMaxPresmoothRadius);
    float weights[kMaxPresmoothRadius + 1];
    float sum = 0.0f;
    for (int i = 0; i <= radius; ++i) {
        weights[i] = std::exp(-0.5f * static_cast<float>(i * i) / (sigma * sigma));
        sum += i == 0 ? weights[i] : 2.0f * weights[i];
    }
    for (int i = 0; i <= radius; ++i) weights[i] /= sum;

    static_assert(kMaxPresmoothRadius == 6, "add the new radii below");
    switch (radius) {
    case 1: gaussianBlur<1>(luma, weights, storage_, row_ + kRowPad, ring_); break;
    case 2: gaussianBlur<2>(luma, weights, storage_, row_ + kRowPad, ring_); break;
    case 3: gaussianBlur<3>(luma, weights, storage_, row_ + kRowPad, ring_); break;
    case 4: gaussianBlur<4>(luma, weights, storage_, row_ + kRowPad, ring_); break;
    case 5: gaussianBlur<5>(luma, weights, storage_, row_ + kRowPad, ring_); break;
    default: gaussianBlur<6>(luma, weights, storage_, row_ + kRowPad, ring_); break;
    }
}

// Level k → k+1 with the 6-tap binomial [1 5 10 10 5 1]/32 per axis (the
// [1 4 6 4 1] blur and the two-pixel average of the decimation in one pass),
// taps 2i−2 … 2i+3 around the new centre 2i + 0.5.
void Pyramid::downsample(int k)
{
    const int wIn = widths_[k];
    const int hIn = heights_[k];
    const int wOut = widths_[k + 1];
    const int hOut = heights_[k + 1];
    const float *in = storage_ + offsets_[k];
    float *out = storage_ + offsets_[k + 1];
    float *column = row_ + kRowPad;  // vertically filtered level-k row
    for (int j = 0; j < hOut; ++j, out += wOut) {
        const float *r0 = in + static_cast<std::size_t>(clampIndex(2 * j - 2, hIn)) * wIn;
        const float *r1 = in + static_cast<std::size_t>(clampIndex(2 * j - 1, hIn)) * wIn;
        const float *r2 = in + static_cast<std::size_t>(clampIndex(2 * j, hIn)) * wIn;
        const float *r3 = in + static_cast<std::size_t>(clampIndex(2 * j + 1, hIn)) * wIn;
        const float *r4 = in + static_cast<std::size_t>(clampIndex(2 * j + 2, hIn)) * wIn;
        const float *r5 = in + static_cast<std::size_t>(clampIndex(2 * j + 3, hIn)) * wIn;
        for (int x = 0; x < wIn; ++x)
            column[x] = (r0[x] + r5[x]) + 5.0f * (r1[x] + r4[x]) + 10.0f * (r2[x] + r3[x]);
        // 2·(wOut−1) + 3 ≤ wIn + 2: three clamped values past the end suffice.
        padByClamping(column, wIn, 3);
        for (int i = 0; i < wOut; ++i) {
            const float *c = column + 2 * i;
            out[i] = ((c[-2] + c[3]) + 5.0f * (c[-1] + c[2]) + 10.0f * (c[0] + c[1])) * (1.0f / 1024.0f);
        }
    }
}

}  // namespace eigentrack
