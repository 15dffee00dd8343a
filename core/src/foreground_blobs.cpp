#include "eigentrack/foreground_blobs.hpp"

#include <algorithm>

#include "eigentrack/background_model.hpp"
#include "eigentrack/capacity.hpp"

namespace eigentrack {

namespace {

bool isForeground(std::uint8_t f) { return f != kForegroundUnknown && f >= kForegroundOne / 2; }
// What a blob is made of: foreground, or pixels that may be the person.
bool mayBePerson(std::uint8_t f) { return f >= kForegroundOne / 2; }

// Rows of the blob's columns, from the top (direction +1) or the bottom
// (−1), until one holds two foreground pixels: a single one is noise.
int firstRow(const ImageView<const std::uint8_t> &fg, const ForegroundBlob &blob, int start, int step)
{
    for (int y = start; y >= 0 && y < fg.height; y += step) {
        const std::uint8_t *row = fg.row(y);
        int n = 0;
        for (int x = blob.x0; x <= blob.x1 && n < 2; ++x) n += mayBePerson(row[x]);
        if (n >= 2) return y;
    }
    return start;
}

}  // namespace

int findForegroundBlobs(const ImageView<const std::uint8_t> &fg, int minColumnPixels, int maxGap, long minPixels,
                        ForegroundBlob *blobs, int capacity)
{
    if (capacity <= 0 || fg.width <= 0 || fg.width > kMaxImageWidth) return 0;
    int counts[kMaxImageWidth] = {};
    for (int y = 0; y < fg.height; ++y) {
        const std::uint8_t *row = fg.row(y);
        for (int x = 0; x < fg.width; ++x) counts[x] += mayBePerson(row[x]);
    }
    int found = 0;
    ForegroundBlob current;
    bool open = false;
    int gap = 0;
    double moment = 0;
    const auto close = [&]() {
        if (!open) return;
        open = false;
        if (current.pixels < minPixels) return;
        current.centre = moment / static_cast<double>(current.pixels);
        // Keep the largest: insert in order, dropping the smallest when full.
        int at = found;
        while (at > 0 && blobs[at - 1].pixels < current.pixels) --at;
        if (at >= capacity) return;
        const int last = std::min(found, capacity - 1);
        for (int i = last; i > at; --i) blobs[i] = blobs[i - 1];
        blobs[at] = current;
        found = std::min(found + 1, capacity);
    };
    for (int x = 0; x < fg.width; ++x) {
        if (counts[x] >= minColumnPixels) {
            if (!open) {
                current = ForegroundBlob();
                current.x0 = x;
                moment = 0;
                open = true;
            }
            current.x1 = x;
            current.pixels += counts[x];
            moment += static_cast<double>(x) * counts[x];
            gap = 0;
        } else if (open && ++gap > maxGap) {
            close();
        }
    }
    close();
    for (int i = 0; i < found; ++i) {
        blobs[i].top = firstRow(fg, blobs[i], 0, 1);
        blobs[i].bottom = firstRow(fg, blobs[i], fg.height - 1, -1);
    }
    return found;
}

ForegroundBlob measureMask(const ImageView<const std::uint8_t> &mask)
{
    ForegroundBlob extent;
    double moment = 0;
    for (int y = 0; y < mask.height; ++y) {
        const std::uint8_t *m = mask.row(y);
        for (int x = 0; x < mask.width; ++x) {
            if (!m[x]) continue;
            if (extent.pixels == 0) extent.x0 = extent.x1 = x, extent.top = y;
            ++extent.pixels;
            moment += x;
            extent.x0 = std::min(extent.x0, x);
            extent.x1 = std::max(extent.x1, x);
            extent.bottom = y;
        }
    }
    if (extent.pixels > 0) extent.centre = moment / static_cast<double>(extent.pixels);
    return extent;
}

long coveredBlobPixels(const ImageView<const std::uint8_t> &fg, const ImageView<const std::uint8_t> &mask,
                       const ForegroundBlob &blob)
{
    long n = 0;
    const int x1 = std::min({blob.x1, fg.width - 1, mask.width - 1});
    const int y1 = std::min(fg.height, mask.height) - 1;
    for (int y = 0; y <= y1; ++y) {
        const std::uint8_t *f = fg.row(y), *m = mask.row(y);
        for (int x = std::max(blob.x0, 0); x <= x1; ++x) n += m[x] != 0 && mayBePerson(f[x]);
    }
    return n;
}

long maskMismatch(const ImageView<const std::uint8_t> &fg, const ImageView<const std::uint8_t> &mask,
                  const bool *ignoreColumn)
{
    long n = 0;
    const int w = std::min(fg.width, mask.width), h = std::min(fg.height, mask.height);
    for (int y = 0; y < h; ++y) {
        const std::uint8_t *f = fg.row(y), *m = mask.row(y);
        for (int x = 0; x < w; ++x)
            if (f[x] != kForegroundUnknown && !(ignoreColumn && ignoreColumn[x])) n += isForeground(f[x]) != (m[x] != 0);
    }
    return n;
}

}  // namespace eigentrack
