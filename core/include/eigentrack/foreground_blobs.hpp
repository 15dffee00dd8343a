#pragma once
// People in the foreground, found without a model: groups of neighbouring
// image columns that hold foreground. Re-acquisition (GradientTracker,
// docs/tracker.md "Re-acquisition") places the body on them when the
// differential terms have lost it.

#include <cstdint>

#include "eigentrack/image.hpp"

namespace eigentrack {

struct ForegroundBlob {
    int x0 = 0, x1 = 0;     // first and last column
    int top = 0, bottom = 0;  // first and last row with at least two foreground pixels
    long pixels = 0;
    double centre = 0;      // mean column of the foreground pixels

    // Share of the blob's box that is foreground: about 0.3-0.6 for a
    // person, near 1 for a panel.
    double fill() const
    {
        return static_cast<double>(pixels) / (static_cast<double>(x1 - x0 + 1) * static_cast<double>(bottom - top + 1));
    }
};

// A pixel of fg (level 0 of a ForegroundPyramid) counts when it is at
// least half foreground or, since nothing says it is background, unknown:
// the pixels a still person has covered since the first frame are
// unknown, and a blob without them would stop at the knees. Columns with at
// least minColumnPixels of them are grouped, bridging gaps of up to maxGap
// columns; groups of fewer than minPixels are dropped (noise, a stray
// hand). Writes the largest up to capacity, largest first, and returns
// their number.
int findForegroundBlobs(const ImageView<const std::uint8_t> &fg, int minColumnPixels, int maxGap, long minPixels,
                        ForegroundBlob *blobs, int capacity);

// The pixels of blob's columns that count for it (as above) and that the
// mask covers.
long coveredBlobPixels(const ImageView<const std::uint8_t> &fg, const ImageView<const std::uint8_t> &mask,
                       const ForegroundBlob &blob);

// A mask's non-zero pixels described as a blob is: their box, count and
// mean column (all 0 for an empty mask, whose fill() is then 0).
ForegroundBlob measureMask(const ImageView<const std::uint8_t> &mask);

// The pixels on which fg and a body mask (non-zero inside) disagree, over
// the pixels whose background is known, outside the columns marked in
// ignoreColumn (nullptr: none; else fg.width entries).
long maskMismatch(const ImageView<const std::uint8_t> &fg, const ImageView<const std::uint8_t> &mask,
                  const bool *ignoreColumn = nullptr);

}  // namespace eigentrack
