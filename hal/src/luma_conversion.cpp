#include "eigentrack/hal/luma_conversion.hpp"

#include "eigentrack/y4m.hpp"

namespace eigentrack::hal {

namespace {

void extractEveryOther(const std::uint8_t *src, int srcStride, int first, const ImageView<std::uint8_t> &dst)
{
    for (int y = 0; y < dst.height; ++y) {
        const std::uint8_t *in = src + static_cast<std::ptrdiff_t>(y) * srcStride + first;
        std::uint8_t *out = dst.row(y);
        for (int x = 0; x < dst.width; ++x) out[x] = in[2 * x];
    }
}

// The core's BT.601 full-range conversion; the chroma it also computes is
// dead code the compiler drops.
void rgbLuma(const std::uint8_t *src, int srcStride, int r, int b, const ImageView<std::uint8_t> &dst)
{
    for (int y = 0; y < dst.height; ++y) {
        const std::uint8_t *in = src + static_cast<std::ptrdiff_t>(y) * srcStride;
        std::uint8_t *out = dst.row(y);
        for (int x = 0; x < dst.width; ++x, in += 3) {
            std::uint8_t u, v;
            rgbToYuv(Rgb8{in[r], in[1], in[b]}, out[x], u, v);
        }
    }
}

}  // namespace

void extractLuma(PackedFormat format, const std::uint8_t *src, int srcStride, const ImageView<std::uint8_t> &dst)
{
    switch (format) {
    case PackedFormat::Yuyv:
        extractEveryOther(src, srcStride, 0, dst);
        break;
    case PackedFormat::Uyvy:
        extractEveryOther(src, srcStride, 1, dst);
        break;
    case PackedFormat::Rgb24:
        rgbLuma(src, srcStride, 0, 2, dst);
        break;
    case PackedFormat::Bgr24:
        rgbLuma(src, srcStride, 2, 0, dst);
        break;
    }
}

}  // namespace eigentrack::hal
