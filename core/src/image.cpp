#include "eigentrack/image.hpp"

namespace eigentrack {

Status gradientMagnitudeSquared(const ImageView<const float> &src, const ImageView<float> &dst)
{
    if (src.empty()) return Status::error(EINVAL, "gradientMagnitudeSquared: empty source image");
    if (!dst.sameSize(src.width, src.height) || dst.data == nullptr)
        return Status::error(EINVAL, "gradientMagnitudeSquared: destination is %d x %d, source %d x %d", dst.width,
                             dst.height, src.width, src.height);
    const int w = src.width;
    const int h = src.height;
    for (int x = 0; x < w; ++x) dst.at(x, 0) = 0.0f;
    for (int y = 1; y < h - 1; ++y) {
        const float *above = src.row(y - 1);
        const float *row = src.row(y);
        const float *below = src.row(y + 1);
        float *out = dst.row(y);
        out[0] = 0.0f;
        for (int x = 1; x < w - 1; ++x) {
            const float gx = 0.5f * (row[x + 1] - row[x - 1]);
            const float gy = 0.5f * (below[x] - above[x]);
            out[x] = gx * gx + gy * gy;
        }
        if (w > 1) out[w - 1] = 0.0f;
    }
    if (h > 1)
        for (int x = 0; x < w; ++x) dst.at(x, h - 1) = 0.0f;
    return Status::ok();
}

}  // namespace eigentrack
