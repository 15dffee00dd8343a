#pragma once
// Images without the heap: ImageView is a non-owning window onto pixels that
// live elsewhere, ImageBuffer owns a fixed-capacity pixel array. Pixel (x, y)
// has its centre at (u, v) = (x, y), the OpenCV convention of camera.hpp.
//
// Sampling is inline because it sits in the tracker's innermost loop (every
// feature point, every iteration, every level).

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "eigentrack/capacity.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

template <typename T>
struct ImageView {
    T *data = nullptr;
    int width = 0;
    int height = 0;
    int stride = 0;  // elements (not bytes) from one row's start to the next

    ImageView() = default;
    ImageView(T *pixels, int w, int h, int rowStride) : data(pixels), width(w), height(h), stride(rowStride) {}
    ImageView(T *pixels, int w, int h) : ImageView(pixels, w, h, w) {}
    // A view of T is also a view of const T.
    template <typename U, typename = std::enable_if_t<std::is_same_v<const U, T> && !std::is_same_v<U, T>>>
    // cppcheck-suppress noExplicitConstructor ; implicit by design, as T* converts to const T*
    ImageView(const ImageView<U> &other)  // NOLINT: implicit by design
        : data(other.data), width(other.width), height(other.height), stride(other.stride)
    {
    }

    T &at(int x, int y) const { return data[static_cast<std::ptrdiff_t>(y) * stride + x]; }
    T *row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * stride; }
    bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
    bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
    std::size_t pixelCount() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
    bool sameSize(int w, int h) const { return width == w && height == h; }
};

// Owns room for MaxPixels pixels of any shape up to that area. A buffer the
// size of a frame is large (kMaxImagePixels floats = 1.2 MB): make it static
// or a member of a static object, never a local variable.
template <typename T, std::size_t MaxPixels>
class ImageBuffer {
public:
    static constexpr std::size_t kCapacity = MaxPixels;

    // Fails with ERANGE, naming the capacity, when w·h exceeds MaxPixels; the
    // pixel values after a successful resize are unspecified.
    Status resize(int w, int h)
    {
        if (w < 0 || h < 0) return Status::error(EINVAL, "image size %d x %d is negative", w, h);
        const unsigned long long pixels = static_cast<unsigned long long>(w) * static_cast<unsigned long long>(h);
        if (pixels > MaxPixels)
            return Status::error(ERANGE, "image of %d x %d = %llu pixels exceeds the buffer capacity %s = %llu pixels",
                                 // cppcheck-suppress knownConditionTrueFalse ; constant per instantiation: names the capacity
                                 w, h, pixels, MaxPixels == kMaxImagePixels ? "kMaxImagePixels" : "MaxPixels",
                                 static_cast<unsigned long long>(MaxPixels));
        width_ = w;
        height_ = h;
        return Status::ok();
    }

    int width() const { return width_; }
    int height() const { return height_; }
    ImageView<T> view() { return ImageView<T>(storage_, width_, height_); }
    ImageView<const T> view() const { return ImageView<const T>(storage_, width_, height_); }
    T &at(int x, int y) { return storage_[static_cast<std::ptrdiff_t>(y) * width_ + x]; }
    const T &at(int x, int y) const { return storage_[static_cast<std::ptrdiff_t>(y) * width_ + x]; }
    void fill(T value)
    {
        const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
        for (std::size_t i = 0; i < n; ++i) storage_[i] = value;
    }

private:
    int width_ = 0;
    int height_ = 0;
    T storage_[MaxPixels];
};

// Bilinear interpolation at (u, v), pixel centres at integers. Coordinates
// outside the image are clamped to its border (NaN counts as outside), so the
// result is always a blend of real pixels. The image must not be empty.
inline float sampleBilinear(const ImageView<const float> &image, float u, float v)
{
    const float maxU = static_cast<float>(image.width - 1);
    const float maxV = static_cast<float>(image.height - 1);
    u = u >= 0.0f ? (u <= maxU ? u : maxU) : 0.0f;
    v = v >= 0.0f ? (v <= maxV ? v : maxV) : 0.0f;
    const int x0 = static_cast<int>(u);
    const int y0 = static_cast<int>(v);
    const int x1 = x0 + 1 < image.width ? x0 + 1 : x0;
    const int y1 = y0 + 1 < image.height ? y0 + 1 : y0;
    const float fx = u - static_cast<float>(x0);
    const float fy = v - static_cast<float>(y0);
    const float *r0 = image.row(y0);
    const float *r1 = image.row(y1);
    const float top = r0[x0] + fx * (r0[x1] - r0[x0]);
    const float bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
    return top + fy * (bottom - top);
}

// Value and gradient at (u, v), in grey levels and grey levels per pixel.
//
// The gradient is the central difference of the bilinear interpolant I:
//   gx = (I(u+1, v) − I(u−1, v)) / 2,   gy = (I(u, v+1) − I(u, v−1)) / 2,
// which equals the bilinear interpolation of the per-pixel central-difference
// images. Unlike the derivative of I itself (piecewise constant, jumping at
// every pixel), it is continuous in (u, v), so a Gauss-Newton step never sees
// the gradient flip as a point crosses a pixel edge; on a linear ramp both
// the value and the gradient are exact.
//
// The samples it needs exist only one pixel inside the border: returns false
// (outputs untouched) unless 1 ≤ u ≤ width−2 and 1 ≤ v ≤ height−2, and for
// images narrower or lower than 4 pixels.
inline bool sampleWithGradient(const ImageView<const float> &image, float u, float v, float &value, float &gx,
                               float &gy)
{
    if (image.width < 4 || image.height < 4) return false;
    if (!(u >= 1.0f && u <= static_cast<float>(image.width - 2) && v >= 1.0f &&
          v <= static_cast<float>(image.height - 2)))
        return false;
    int x0 = static_cast<int>(u);
    int y0 = static_cast<int>(v);
    // On the last valid column/row use the cell to the left/above with a
    // weight of 1, so that column x0+2 / row y0+2 still exists.
    if (x0 > image.width - 3) x0 = image.width - 3;
    if (y0 > image.height - 3) y0 = image.height - 3;
    const float fx = u - static_cast<float>(x0);
    const float fy = v - static_cast<float>(y0);
    const float *above = image.row(y0 - 1) + x0;
    const float *r0 = image.row(y0) + x0;
    const float *r1 = image.row(y0 + 1) + x0;
    const float *below = image.row(y0 + 2) + x0;

    const float top = r0[0] + fx * (r0[1] - r0[0]);
    const float bottom = r1[0] + fx * (r1[1] - r1[0]);
    value = top + fy * (bottom - top);

    // Central differences at the four surrounding pixels (times 2).
    const float dx00 = r0[1] - r0[-1], dx10 = r0[2] - r0[0];
    const float dx01 = r1[1] - r1[-1], dx11 = r1[2] - r1[0];
    const float dy00 = r1[0] - above[0], dy10 = r1[1] - above[1];
    const float dy01 = below[0] - r0[0], dy11 = below[1] - r0[1];
    const float gxTop = dx00 + fx * (dx10 - dx00);
    const float gxBottom = dx01 + fx * (dx11 - dx01);
    const float gyTop = dy00 + fx * (dy10 - dy00);
    const float gyBottom = dy01 + fx * (dy11 - dy01);
    gx = 0.5f * (gxTop + fy * (gxBottom - gxTop));
    gy = 0.5f * (gyTop + fy * (gyBottom - gyTop));
    return true;
}

// Per-pixel squared gradient magnitude gx² + gy² by central differences, for
// choosing feature points (rank by it, or compare with threshold²: squared,
// the loop vectorises, which a per-pixel sqrt under math-errno does not). The
// one-pixel border, where sampleWithGradient is invalid, is set to 0 so that
// it is never chosen. dst must have src's size.
Status gradientMagnitudeSquared(const ImageView<const float> &src, const ImageView<float> &dst);

}  // namespace eigentrack
