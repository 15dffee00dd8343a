#include "eigentrack/background_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace eigentrack {

Status BackgroundModel::reset(int width, int height)
{
    if (width <= 0 || height <= 0 || static_cast<std::size_t>(width) * height > kMaxImagePixels)
        return Status::error(ERANGE, "background of %d x %d exceeds kMaxImagePixels = %zu", width, height,
                             kMaxImagePixels);
    width_ = width;
    height_ = height;
    std::fill(mean_, mean_ + static_cast<std::size_t>(width) * height, kUnseen);
    return Status::ok();
}

void BackgroundModel::initialize(const ImageView<const float> &frame, const ImageView<const std::uint8_t> &mask)
{
    for (int y = 0; y < height_; ++y) {
        const float *in = frame.row(y);
        const std::uint8_t *m = mask.row(y);
        const std::size_t row = static_cast<std::size_t>(y) * width_;
        for (int x = 0; x < width_; ++x) {
            last_[row + x] = static_cast<std::uint8_t>(std::clamp(in[x] + 0.5f, 0.0f, 255.0f));
            still_[row + x] = 0;
            mean_[row + x] = m[x] ? kUnseen : static_cast<std::uint16_t>(std::lround(in[x] * kScale));
        }
    }
}

void BackgroundModel::update(const ImageView<const float> &frame, const ImageView<const std::uint8_t> &mask,
                             float rate, float stillGrey, int stillFrames)
{
    const int needed = std::clamp(stillFrames, 1, 255);
    // A local width: stores through the byte pointers could otherwise alias width_.
    const int width = width_;
    for (int y = 0; y < height_; ++y) {
        const float *in = frame.row(y);
        const std::uint8_t *m = mask.row(y);
        const std::size_t row = static_cast<std::size_t>(y) * width;
        std::uint16_t *b = mean_ + row;
        std::uint8_t *last = last_ + row, *still = still_ + row;
        // Every pixel computes both of its possible new means and then
        // selects one: without branches (and with the comparisons as 0/1
        // integers) the compiler vectorises the row.
        for (int x = 0; x < width; ++x) {
            const float v = in[x];
            const std::uint16_t mean = b[x];
            const int unchanged = static_cast<int>(std::fabs(v - last[x]) < stillGrey);
            const int count = (still[x] + (still[x] != 255)) * unchanged;
            still[x] = static_cast<std::uint8_t>(count);
            last[x] = static_cast<std::uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
            const float scaled = v * kScale;
            const float old = mean;
            const auto first = static_cast<std::uint16_t>(std::min(scaled + 0.5f, 65534.0f));
            const auto blended = static_cast<std::uint16_t>(std::min(old + rate * (scaled - old) + 0.5f, 65534.0f));
            const bool uncovered = m[x] == 0;
            const std::uint16_t seen = (uncovered & (count >= 1)) ? blended : mean;
            const std::uint16_t entered = (uncovered & (count >= needed)) ? first : mean;
            b[x] = mean == kUnseen ? entered : seen;
        }
    }
}

void BackgroundModel::foreground(const ImageView<const float> &frame, float low, float high,
                                 const ImageView<std::uint8_t> &out) const
{
    const float gain = kForegroundOne / std::max(high - low, 1e-3f);
    const int width = width_;
    for (int y = 0; y < height_; ++y) {
        const float *in = frame.row(y);
        const std::uint16_t *b = mean_ + static_cast<std::size_t>(y) * width;
        std::uint8_t *o = out.row(y);
        // Unseen pixels compute a probability too and discard it: branch-free, vectorised.
        for (int x = 0; x < width; ++x) {
            const std::uint16_t mean = b[x];
            const float d = std::fabs(in[x] - mean * (1.0f / kScale)) - low;
            const auto p = static_cast<std::uint8_t>(std::clamp(d * gain, 0.0f, static_cast<float>(kForegroundOne)));
            o[x] = mean == kUnseen ? kForegroundUnknown : p;
        }
    }
}

float BackgroundModel::noiseSigma(const ImageView<const float> &frame, int stride) const
{
    // Quarter-grey-level bins up to 64 grey levels; larger differences are
    // foreground and only count towards the total.
    constexpr int kBins = 256;
    int histogram[kBins] = {};
    int total = 0;
    for (int y = 0; y < height_; y += stride) {
        const float *in = frame.row(y);
        const std::uint16_t *b = mean_ + static_cast<std::size_t>(y) * width_;
        for (int x = 0; x < width_; x += stride) {
            if (b[x] == kUnseen) continue;
            const int bin = static_cast<int>(std::fabs(in[x] - b[x] * (1.0f / kScale)) * 4.0f);
            ++histogram[std::min(bin, kBins - 1)];
            ++total;
        }
    }
    if (total == 0) return 0.0f;
    int seen = 0, bin = 0;
    while (bin < kBins - 1 && 2 * (seen + histogram[bin]) < total) seen += histogram[bin++];
    return 1.4826f * (bin + 0.5f) / 4.0f;
}

float BackgroundModel::exposureRatio(const ImageView<const float> &frame, const ImageView<const std::uint8_t> &mask,
                                     int stride) const
{
    // Bins of 0.5 % in log ratio over ln ½ .. ln 2: 278 of them; a frame of
    // thousands of background pixels puts the median within a bin.
    constexpr float kLogRange = 0.6931472f;  // ln 2
    constexpr float kBinWidth = 0.005f;
    constexpr int kBins = static_cast<int>(2.0f * kLogRange / kBinWidth) + 1;
    int histogram[kBins] = {};
    int total = 0;
    constexpr float kMinGrey = 16.0f, kSaturated = 254.0f;
    for (int y = 0; y < height_; y += stride) {
        const float *in = frame.row(y);
        const std::uint8_t *m = mask.row(y);
        const std::uint16_t *b = mean_ + static_cast<std::size_t>(y) * width_;
        for (int x = 0; x < width_; x += stride) {
            if (b[x] == kUnseen || m[x] != 0) continue;
            const float model = b[x] * (1.0f / kScale);
            if (model < kMinGrey || in[x] >= kSaturated || in[x] <= 0.0f) continue;
            const float r = std::log(in[x] / model);
            if (!(r > -kLogRange && r < kLogRange)) continue;
            ++histogram[static_cast<int>((r + kLogRange) / kBinWidth)];
            ++total;
        }
    }
    if (total < kMinExposurePixels) return 0.0f;
    int seen = 0, bin = 0;
    while (bin < kBins - 1 && 2 * (seen + histogram[bin]) < total) seen += histogram[bin++];
    // Linear within the median's bin.
    const float within = histogram[bin] > 0 ? (0.5f * total - seen) / histogram[bin] : 0.5f;
    return std::exp(-kLogRange + (bin + within) * kBinWidth);
}

Status ForegroundPyramid::build(const BackgroundModel &background, const ImageView<const float> &frame, int levels,
                                float low, float high)
{
    if (levels < 1 || levels > kMaxPyramidLevels)
        return Status::error(ERANGE, "%d foreground levels (kMaxPyramidLevels = %d)", levels, kMaxPyramidLevels);
    if (!frame.sameSize(background.width(), background.height()))
        return Status::error(EINVAL, "frame of %d x %d does not match the background model of %d x %d", frame.width,
                             frame.height, background.width(), background.height());
    std::size_t offset = 0;
    for (int k = 0; k < levels; ++k) {
        widths_[k] = Pyramid::levelExtent(frame.width, k);
        heights_[k] = Pyramid::levelExtent(frame.height, k);
        offsets_[k] = offset;
        offset += static_cast<std::size_t>(widths_[k]) * heights_[k];
    }
    levelCount_ = levels;
    background.foreground(frame, low, high,
                          ImageView<std::uint8_t>(storage_ + offsets_[0], widths_[0], heights_[0]));
    foregroundPixels_ = 0;
    for (int y = 0; y < heights_[0]; ++y) {
        const std::uint8_t *row = level(0).row(y);
        int count = 0;
        for (int x = 0; x < widths_[0]; ++x) count += (row[x] >= kForegroundOne / 2) & (row[x] != kForegroundUnknown);
        foregroundPixels_ += count;
    }
    for (int k = 1; k < levels; ++k) {
        const ImageView<const std::uint8_t> fine = level(k - 1);
        ImageView<std::uint8_t> coarse(storage_ + offsets_[k], widths_[k], heights_[k]);
        const int pairs = std::min(coarse.width, fine.width / 2);  // columns with two taps in the finer level
        for (int y = 0; y < coarse.height; ++y) {
            const std::uint8_t *r0 = fine.row(std::min(2 * y, fine.height - 1));
            const std::uint8_t *r1 = fine.row(std::min(2 * y + 1, fine.height - 1));
            std::uint8_t *o = coarse.row(y);
            // The rule: the rounded mean of the known taps, unknown if none is.
            const auto average = [&](int x) {
                const int x0 = std::min(2 * x, fine.width - 1), x1 = std::min(2 * x + 1, fine.width - 1);
                const std::uint8_t taps[4] = {r0[x0], r0[x1], r1[x0], r1[x1]};
                int sum = 0, known = 0;
                for (std::uint8_t t : taps)
                    if (t != kForegroundUnknown) {
                        sum += t;
                        ++known;
                    }
                o[x] = known ? static_cast<std::uint8_t>((sum + known / 2) / known) : kForegroundUnknown;
            };
            // Nearly every block has four known taps, whose mean is a shift:
            // that for the whole row (vectorised), then the rule where a tap
            // was unknown and in the odd last column.
            int unknown = 0;
            for (int x = 0; x < pairs; ++x) {
                const int t0 = r0[2 * x], t1 = r0[2 * x + 1], t2 = r1[2 * x], t3 = r1[2 * x + 1];
                o[x] = static_cast<std::uint8_t>((t0 + t1 + t2 + t3 + 2) >> 2);
                unknown |= std::max(std::max(t0, t1), std::max(t2, t3)) == kForegroundUnknown;
            }
            if (unknown)
                for (int x = 0; x < pairs; ++x)
                    if (std::max({r0[2 * x], r0[2 * x + 1], r1[2 * x], r1[2 * x + 1]}) == kForegroundUnknown) average(x);
            for (int x = pairs; x < coarse.width; ++x) average(x);
        }
    }
    return Status::ok();
}

namespace {

// Probability of each stored foreground value: a table rather than a
// multiplication, which on aarch64 would be fused into the differences
// below when all four come from one block (changing their rounding).
struct ProbabilityTable {
    float value[256];
    constexpr ProbabilityTable() : value()
    {
        for (int i = 0; i < 256; ++i) value[i] = static_cast<float>(i) * (1.0f / kForegroundOne);
    }
};
constexpr ProbabilityTable kProbability;

}  // namespace

bool sampleForeground(const ImageView<const std::uint8_t> &map, float u, float v, float &probability,
                      float unknownValue)
{
    if (!(u >= 0.0f && v >= 0.0f && u <= map.width - 1.001f && v <= map.height - 1.001f)) return false;
    const int x0 = static_cast<int>(u), y0 = static_cast<int>(v);
    const float fx = u - x0, fy = v - y0;
    const std::uint8_t *top = map.row(y0) + x0, *bottom = top + map.stride;
    const std::uint8_t taps[4] = {top[0], top[1], bottom[0], bottom[1]};
    float p[4];
    // Nearly every sample lies where the whole neighbourhood is known: one
    // test for the four taps, and no per-tap branches.
    if ((taps[0] != kForegroundUnknown) & (taps[1] != kForegroundUnknown) & (taps[2] != kForegroundUnknown) &
        (taps[3] != kForegroundUnknown)) {
        for (int i = 0; i < 4; ++i) p[i] = kProbability.value[taps[i]];
    } else {
        for (int i = 0; i < 4; ++i) {
            if (taps[i] != kForegroundUnknown) p[i] = kProbability.value[taps[i]];
            else if (unknownValue >= 0) p[i] = unknownValue;
            else return false;
        }
    }
    const float upper = p[0] + fx * (p[1] - p[0]), lower = p[2] + fx * (p[3] - p[2]);
    probability = upper + fy * (lower - upper);
    return true;
}

void rasterizeBodyMask(const BodyModel &body, float marginPx, ImageView<std::uint8_t> mask)
{
    // Pixels whose distance from an analytic span end is below this are
    // decided by the exact test (the rounding of either is many orders
    // smaller).
    constexpr double kUncertainPx = 1e-3;
    for (int y = 0; y < mask.height; ++y) std::memset(mask.row(y), 0, static_cast<std::size_t>(mask.width));
    for (int i = 0; i < body.capsuleCount(); ++i) {
        Eigen::Vector2d a, b;
        double r;
        body.stadium(i, a, b, r);
        r += marginPx;
        const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - r)));
        const int x1 = std::min(mask.width - 1, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + r)));
        const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - r)));
        const int y1 = std::min(mask.height - 1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + r)));
        const Eigen::Vector2d ab = b - a;
        const double len2 = std::max(ab.squaredNorm(), 1e-12);
        const double r2 = r * r;
        // The rule: a pixel is covered when its centre is within r of the
        // segment a–b.
        const auto inside = [&](int x, int y) {
            const Eigen::Vector2d p(x, y);
            const double s = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
            return (p - a - s * ab).squaredNorm() <= r2;
        };
        // A stadium is convex, so the pixels it covers in a row are one
        // span: find its two ends by the rule and fill between them.
        const auto fillByRule = [&](int y) {
            int left = x0;
            while (left <= x1 && !inside(left, y)) ++left;
            if (left > x1) return;
            int right = x1;
            while (right > left && !inside(right, y)) --right;
            std::memset(mask.row(y) + left, 255, static_cast<std::size_t>(right - left) + 1);
        };
        // The span is also known in closed form: the union of the rows of
        // the two end discs and of the band between them (two slabs; none
        // for a segment far shorter than kUncertainPx). That decides every
        // pixel except one within kUncertainPx of an end, where the rule
        // does. Nearly axis-parallel segments (a slab's bound divides by a
        // tiny component) use the rule throughout.
        const double length = std::sqrt(ab.squaredNorm());
        const bool band = length > 1e-6;
        const bool closedForm = std::isfinite(length) && std::isfinite(r) &&
                                (!band || (std::fabs(ab.x()) >= 1e-4 * length && std::fabs(ab.y()) >= 1e-4 * length));
        if (!closedForm) {
            for (int y = y0; y <= y1; ++y) fillByRule(y);
            continue;
        }
        const double rl = std::fabs(r) * length, axisTerm = ab.x() * a.x(), crossTerm = ab.y() * a.x();
        const double invX = band ? 1.0 / ab.x() : 0.0, invY = band ? 1.0 / ab.y() : 0.0;
        const double yLow = std::min(a.y(), b.y()), yHigh = std::max(a.y(), b.y());
        const Eigen::Vector2d *const ends[2] = {&a, &b};
        // The first pixel at or after a span's start, the last at or before
        // its end, and whether a pixel of [x0, x1] lies within kUncertainPx
        // of either (std::ceil, std::floor and std::round are library calls
        // on the x86-64 baseline).
        const auto inRange = [&](int x) { return x >= x0 && x <= x1; };
        const auto firstPixel = [&](double start, bool &uncertain) {
            const double clamped = std::clamp(start, x0 - 1.0, x1 + 1.0);
            int pixel = static_cast<int>(clamped);
            pixel += pixel < clamped;
            const double above = pixel - clamped;
            uncertain = (above < kUncertainPx && inRange(pixel)) || (above > 1.0 - kUncertainPx && inRange(pixel - 1));
            return pixel;
        };
        const auto lastPixel = [&](double end, bool &uncertain) {
            const double clamped = std::clamp(end, x0 - 1.0, x1 + 1.0);
            int pixel = static_cast<int>(clamped);
            pixel -= pixel > clamped;
            const double below = clamped - pixel;
            uncertain = (below < kUncertainPx && inRange(pixel)) || (below > 1.0 - kUncertainPx && inRange(pixel + 1));
            return pixel;
        };
        for (int y = y0; y <= y1; ++y) {
            double lo = HUGE_VAL, hi = -HUGE_VAL;
            for (const Eigen::Vector2d *end : ends) {
                const double dy = y - end->y(), h = r2 - dy * dy;
                if (h < 0) continue;
                const double w = std::sqrt(h);
                lo = std::min(lo, end->x() - w);
                hi = std::max(hi, end->x() + w);
            }
            if (band) {
                // 0 <= (p - a)·ab <= |ab|² and |ab × (p - a)| <= r·|ab|.
                const double qy = y - a.y();
                const double along = axisTerm - qy * ab.y(), across = ab.x() * qy + crossTerm;
                const double s0 = along * invX, s1 = (along + len2) * invX;
                const double c0 = (across - rl) * invY, c1 = (across + rl) * invY;
                const double bandLo = std::max(std::min(s0, s1), std::min(c0, c1));
                const double bandHi = std::min(std::max(s0, s1), std::max(c0, c1));
                if (bandLo <= bandHi) {
                    lo = std::min(lo, bandLo);
                    hi = std::max(hi, bandHi);
                }
            }
            if (!(lo <= hi)) {
                // Empty: certain unless the row grazes the stadium.
                const double gap = y < yLow ? yLow - y : (y > yHigh ? y - yHigh : 0.0);
                if (!(gap > std::fabs(r) + kUncertainPx)) fillByRule(y);
                continue;
            }
            bool uncertainLo = false, uncertainHi = false;
            const int left = std::max(firstPixel(lo, uncertainLo), x0);
            const int right = std::min(lastPixel(hi, uncertainHi), x1);
            if (uncertainLo || uncertainHi) {
                fillByRule(y);
                continue;
            }
            if (left <= right) std::memset(mask.row(y) + left, 255, static_cast<std::size_t>(right - left) + 1);
        }
    }
}

}  // namespace eigentrack
