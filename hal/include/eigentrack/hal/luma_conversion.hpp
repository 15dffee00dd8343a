#pragma once
// Luma from the packed formats a camera may offer when it has no planar
// YUV: the Y samples of YUYV/UYVY, and BT.601 full-range luma of 24-bit
// RGB (the core's rgbToYuv). Each writes width × height bytes into dst.

#include <cstdint>

#include "eigentrack/image.hpp"

namespace eigentrack::hal {

enum class PackedFormat : std::uint8_t {
    Yuyv,    // Y0 U Y1 V
    Uyvy,    // U Y0 V Y1
    Rgb24,   // bytes R G B (V4L2 RGB24, libcamera BGR888)
    Bgr24,   // bytes B G R (V4L2 BGR24, libcamera RGB888)
};

// src points at the first row; srcStride is in bytes.
void extractLuma(PackedFormat format, const std::uint8_t *src, int srcStride, const ImageView<std::uint8_t> &dst);

}  // namespace eigentrack::hal
