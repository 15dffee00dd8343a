#include "eigentrack/host/overlay.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "eigentrack/json.hpp"
#include "eigentrack/kinematics.hpp"

namespace eigentrack::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

void plot(RgbImage &image, int x, int y, Rgb8 colour, int thickness)
{
    const int lo = -(thickness - 1) / 2, hi = thickness / 2;
    for (int dy = lo; dy <= hi; ++dy)
        for (int dx = lo; dx <= hi; ++dx)
            if (image.contains(x + dx, y + dy)) image.at(x + dx, y + dy) = colour;
}

// 3 × 5 glyphs, rows from the top, '1' = ink.
const char *glyph(char c)
{
    static const char *kDigits[10] = {
        "111101101101111", "010110010010111", "111001111100111", "111001111001111", "101101111001001",
        "111100111001111", "111100111101111", "111001001001001", "111101111101111", "111101111001111",
    };
    static const char *kLetters[26] = {
        "010101111101101", "110101110101110", "011100100100011", "110101101101110", "111100110100111",
        "111100110100100", "011100101101011", "101101111101101", "111010010010111", "001001001101010",
        "101101110101101", "100100100100111", "101111111101101", "110101101101101", "010101101101010",
        "110101110100100", "010101101110011", "110101110101101", "011100010001110", "111010010010010",
        "101101101101111", "101101101101010", "101101111111101", "101101010101101", "101101010010010",
        "111001010100111",
    };
    if (c >= '0' && c <= '9') return kDigits[c - '0'];
    const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (u >= 'A' && u <= 'Z') return kLetters[u - 'A'];
    switch (c) {
    case '.': return "000000000000010";
    case ':': return "000010000010000";
    case '-': return "000000111000000";
    case '/': return "001001010100100";
    default: return nullptr;
    }
}

bool projectPoint(const Camera &camera, const Eigen::Vector3d &world, Eigen::Vector2d &uv, double &depth)
{
    const Eigen::Vector3d c = camera.toCamera(world);
    depth = c.z();
    return c.z() > 1e-6 && camera.project(c, uv);
}

Rgb8 stateColour(const OverlayStyle &style, SegmentState state)
{
    switch (state) {
    case SegmentState::Observed: return style.observed;
    case SegmentState::Completed: return style.completed;
    case SegmentState::Unknown: break;
    }
    return style.unknown;
}

void check(const Status &status)
{
    if (!status.isOk()) throw std::runtime_error(status.message());
}

}  // namespace

std::vector<std::uint8_t> RgbImage::bytes() const
{
    std::vector<std::uint8_t> out(pixels.size() * 3);
    for (std::size_t i = 0; i < pixels.size(); ++i) {
        out[3 * i] = pixels[i].r;
        out[3 * i + 1] = pixels[i].g;
        out[3 * i + 2] = pixels[i].b;
    }
    return out;
}

RgbImage rgbFromGrey(const std::uint8_t *luma, int width, int height)
{
    RgbImage image(width, height);
    for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = {luma[i], luma[i], luma[i]};
    return image;
}

void drawLine(RgbImage &image, const Eigen::Vector2d &a, const Eigen::Vector2d &b, Rgb8 colour, int thickness)
{
    // Only the part within a generous box around the image is walked, so
    // that a far-off end (a point near the camera plane) costs nothing.
    if (!a.allFinite() || !b.allFinite()) return;
    const double limit = 2.0 * std::max(image.width, image.height);
    double t0 = 0, t1 = 1;
    for (int k = 0; k < 2; ++k) {
        const double d = b[k] - a[k];
        if (std::abs(d) < 1e-12) {
            if (std::abs(a[k]) > limit) return;
            continue;
        }
        double lo = (-limit - a[k]) / d, hi = (limit - a[k]) / d;
        if (lo > hi) std::swap(lo, hi);
        t0 = std::max(t0, lo), t1 = std::min(t1, hi);
    }
    if (t0 > t1) return;
    const Eigen::Vector2d p = a + t0 * (b - a), q = a + t1 * (b - a);
    const int steps = static_cast<int>(std::ceil(std::max(std::abs(q.x() - p.x()), std::abs(q.y() - p.y())))) + 1;
    for (int i = 0; i <= steps; ++i) {
        const Eigen::Vector2d r = p + (static_cast<double>(i) / steps) * (q - p);
        plot(image, static_cast<int>(std::lround(r.x())), static_cast<int>(std::lround(r.y())), colour, thickness);
    }
}

void drawArc(RgbImage &image, const Eigen::Vector2d &centre, double radius, double from, double to, Rgb8 colour,
             int thickness)
{
    if (!(radius > 0) || !centre.allFinite() || radius > 4.0 * std::max(image.width, image.height)) return;
    const int steps = std::max(8, static_cast<int>(std::ceil(std::abs(to - from) * radius * 1.5)));
    for (int i = 0; i <= steps; ++i) {
        const double angle = from + (to - from) * i / steps;
        plot(image, static_cast<int>(std::lround(centre.x() + radius * std::cos(angle))),
             static_cast<int>(std::lround(centre.y() + radius * std::sin(angle))), colour, thickness);
    }
}

void drawText(RgbImage &image, int x, int y, const std::string &text, Rgb8 colour, int scale)
{
    scale = std::max(1, scale);
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char *g = glyph(text[i]);
        const int left = x + static_cast<int>(i) * 4 * scale;
        if (!g) continue;
        for (int row = 0; row < 5; ++row)
            for (int col = 0; col < 3; ++col)
                if (g[row * 3 + col] == '1')
                    for (int dy = 0; dy < scale; ++dy)
                        for (int dx = 0; dx < scale; ++dx)
                            if (image.contains(left + col * scale + dx, y + row * scale + dy))
                                image.at(left + col * scale + dx, y + row * scale + dy) = colour;
    }
}

void drawBody(RgbImage &image, const Camera &camera, const Skeleton &skeleton, const BodyShape &shape,
              const Pose &pose, const std::vector<SegmentState> &states, const OverlayStyle &style)
{
    WorldPose world;
    forwardKinematics(skeleton, pose, world);
    for (int k = 0; k < shape.count; ++k) {
        const Capsule &c = shape.capsules[k];
        if (c.joint < 0 || c.joint >= skeleton.jointCount() || !(c.radius > 0)) continue;
        Eigen::Vector2d a, b;
        double za, zb;
        if (!projectPoint(camera, world.joint[c.joint].apply(c.a), a, za) ||
            !projectPoint(camera, world.joint[c.joint].apply(c.b), b, zb))
            continue;
        const SegmentState state =
            c.joint < static_cast<int>(states.size()) ? states[c.joint] : SegmentState::Unknown;
        const Rgb8 colour = stateColour(style, state);
        const double ra = camera.fx * c.radius / za, rb = camera.fx * c.radius / zb;
        const Eigen::Vector2d axis = b - a;
        const double length = axis.norm();
        if (length < 1e-6) {
            drawArc(image, a, std::max(ra, rb), 0, 2 * kPi, colour, style.thickness);
            continue;
        }
        const Eigen::Vector2d along = axis / length, across(-along.y(), along.x());
        drawLine(image, a + ra * across, b + rb * across, colour, style.thickness);
        drawLine(image, a - ra * across, b - rb * across, colour, style.thickness);
        const double heading = std::atan2(along.y(), along.x());
        // The outer halves of the end circles: a's faces away from b.
        drawArc(image, a, ra, heading + kPi / 2, heading + 3 * kPi / 2, colour, style.thickness);
        drawArc(image, b, rb, heading - kPi / 2, heading + kPi / 2, colour, style.thickness);
        drawLine(image, a, b, colour, 1);
    }
}

void drawSkeleton(RgbImage &image, const Camera &camera, const Skeleton &skeleton, const Pose &pose, Rgb8 colour)
{
    WorldPose world;
    forwardKinematics(skeleton, pose, world);
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        Eigen::Vector2d from, to;
        double depth;
        if (!projectPoint(camera, world.joint[j].t, from, depth)) continue;
        // A joint its position channels carry away from its OFFSET (Bandai's
        // Hips under joint_Root) hangs on no bone.
        const int parent = skeleton.joint(j).parent;
        const bool onBone = (pose.translation[j] - skeleton.joint(j).offset).norm() <=
                            1e-6 * std::max(1.0, skeleton.joint(j).offset.norm());
        if (parent >= 0 && onBone && projectPoint(camera, world.joint[parent].t, to, depth)) drawLine(image, to, from, colour);
        if (skeleton.joint(j).hasEndSite &&
            projectPoint(camera, world.joint[j].apply(skeleton.joint(j).endSite), to, depth))
            drawLine(image, from, to, colour);
    }
}

std::vector<LoggedFrame> loadTrackLog(const std::string &path, const Skeleton &skeleton)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open (" + std::strerror(errno) + ")");
    auto document = std::make_unique<JsonDocument>();
    std::vector<LoggedFrame> frames;
    std::string line;
    char name[kMaxJointNameLength];
    for (int lineNumber = 1; std::getline(in, line); ++lineNumber) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const std::string where = path + ":" + std::to_string(lineNumber);
        check(document->parse(line.data(), line.size(), where.c_str()));
        const JsonValue root = document->root();
        int frame = -1;
        JsonValue value;
        check(root.require("frame", value));
        check(value.getInteger(frame, 0, 1 << 24));
        const JsonValue observed = root.member("observed"), completed = root.member("completed");
        if (!observed.exists() && !completed.exists()) continue;
        if (frame >= static_cast<int>(frames.size())) frames.resize(frame + 1);
        LoggedFrame &entry = frames[frame];
        entry.hasStates = true;
        entry.states.assign(skeleton.jointCount(), SegmentState::Unknown);
        for (const auto &[list, state] : {std::pair{observed, SegmentState::Observed},
                                          std::pair{completed, SegmentState::Completed}}) {
            if (!list.exists()) continue;
            if (!list.isArray()) check(list.fail(EINVAL, "must be an array of joint names"));
            for (int i = 0; i < list.size(); ++i) {
                check(list[i].getString(name, sizeof name));
                const int joint = skeleton.find(name);
                if (joint < 0) check(list[i].fail(ENOENT, "names no joint of the skeleton"));
                entry.states[joint] = state;
            }
        }
    }
    return frames;
}

RgbImage contactSheet(const std::vector<RgbImage> &tiles, const std::vector<std::string> &labels, int columns)
{
    if (tiles.empty()) throw std::runtime_error("contact sheet: no frames");
    columns = std::max(1, std::min(columns, static_cast<int>(tiles.size())));
    const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
    const int w = tiles[0].width, h = tiles[0].height, gap = 4;
    RgbImage sheet(columns * w + (columns + 1) * gap, rows * h + (rows + 1) * gap, Rgb8{24, 24, 24});
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        if (tiles[i].width != w || tiles[i].height != h) throw std::runtime_error("contact sheet: tiles differ in size");
        const int x0 = gap + static_cast<int>(i % columns) * (w + gap);
        const int y0 = gap + static_cast<int>(i / columns) * (h + gap);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) sheet.at(x0 + x, y0 + y) = tiles[i].at(x, y);
        if (i < labels.size()) {
            // A dark box behind the label keeps it readable on any frame.
            const int boxWidth = static_cast<int>(labels[i].size()) * 8 + 4;
            for (int y = 0; y < 14 && y < h; ++y)
                for (int x = 0; x < boxWidth && x < w; ++x) sheet.at(x0 + x, y0 + y) = {0, 0, 0};
            drawText(sheet, x0 + 2, y0 + 2, labels[i], {255, 255, 255}, 2);
        }
    }
    return sheet;
}

std::vector<double> rotationChannelSeries(const Motion &motion, int joint, int axis)
{
    const Joint &j = motion.skeleton.joint(joint);
    int channel = -1;
    for (int c = 0; c < j.channelCount; ++c)
        if (isRotation(j.channels[c]) && channelAxis(j.channels[c]) == axis) channel = j.firstChannel + c;
    if (channel < 0)
        throw std::runtime_error(std::string("joint ") + j.name + " has no " + std::string(1, "XYZ"[axis]) +
                                 "rotation channel");
    std::vector<double> series;
    for (const std::vector<double> &frame : motion.frames) {
        double value = frame[channel];
        if (!series.empty()) value -= 360.0 * std::round((value - series.back()) / 360.0);
        series.push_back(value);
    }
    return series;
}

std::vector<ShadedInterval> hiddenIntervals(const OcclusionTruth &truth, int joint, double fps)
{
    std::vector<ShadedInterval> intervals;
    for (int f = 0; f < static_cast<int>(truth.frames.size()); ++f) {
        if (!truth.isHidden(f, joint)) continue;
        const double begin = (f - 0.5) / fps, end = (f + 0.5) / fps;
        if (!intervals.empty() && intervals.back().end >= begin - 1e-9) intervals.back().end = end;
        else intervals.push_back({begin, end});
    }
    return intervals;
}

}  // namespace eigentrack::host
