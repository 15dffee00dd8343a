#pragma once
// What a user looks at after tracking (docs/overlay.md): the tracked body
// drawn over the frames it was tracked in, with the segments the tracker
// observed and those it completed from the eigenbasis in different
// colours; a contact sheet of a few such frames; and the series for the
// plot of one joint angle over time with the occlusion windows shaded.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "eigentrack/camera.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/occlusion.hpp"
#include "eigentrack/host/plot.hpp"
#include "eigentrack/pose.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/y4m.hpp"

namespace eigentrack::host {

// An RGB picture, row-major from the top.
struct RgbImage {
    int width = 0;
    int height = 0;
    std::vector<Rgb8> pixels;

    RgbImage() = default;
    RgbImage(int w, int h, Rgb8 fill = {0, 0, 0}) : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, fill) {}
    Rgb8 &at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
    const Rgb8 &at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
    bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
    // The bytes for writePng (3 channels).
    std::vector<std::uint8_t> bytes() const;
};

RgbImage rgbFromGrey(const std::uint8_t *luma, int width, int height);

// Drawing, clipped to the image. Lines are `thickness` pixels wide
// (a square brush along a DDA walk); circles and arcs are their outlines.
void drawLine(RgbImage &image, const Eigen::Vector2d &a, const Eigen::Vector2d &b, Rgb8 colour, int thickness = 1);
// The arc from angle `from` to `to` (radians, image axes: 0 is +u, π/2 is +v).
void drawArc(RgbImage &image, const Eigen::Vector2d &centre, double radius, double from, double to, Rgb8 colour,
             int thickness = 1);
// Digits, upper-case letters, space, '.', ':', '-' and '/', in a 3 × 5 pixel
// font scaled by `scale`, top-left corner at (x, y); others draw as blanks.
void drawText(RgbImage &image, int x, int y, const std::string &text, Rgb8 colour, int scale = 1);

// What the tracker did with a joint's segments in a frame (the track log).
enum class SegmentState : std::uint8_t { Unknown, Observed, Completed };

struct OverlayStyle {
    Rgb8 observed{40, 220, 60};    // green
    Rgb8 completed{255, 60, 200};  // magenta
    Rgb8 unknown{0, 200, 255};     // cyan: no log, or the log says nothing of the joint
    Rgb8 truth{255, 255, 255};     // the true skeleton, when drawn
    int thickness = 1;
};

// The capsules of the pose as the camera sees them: per capsule, the two
// lines joining its end circles' sides and the outer half of each end
// circle (radii projected at each end's depth), plus its axis, in the
// colour of its joint's state (states: one per joint; empty = all Unknown).
// Capsules with an end behind the camera are left out.
void drawBody(RgbImage &image, const Camera &camera, const Skeleton &skeleton, const BodyShape &shape,
              const Pose &pose, const std::vector<SegmentState> &states, const OverlayStyle &style);
// Lines from every joint's origin to its parent's (and to its End Site), one
// pixel wide; a joint whose translation is not its OFFSET (a root's child
// moved by position channels) is not joined to its parent.
void drawSkeleton(RgbImage &image, const Camera &camera, const Skeleton &skeleton, const Pose &pose, Rgb8 colour);

// The per-frame states from a JSON-lines log of `eigentrack track`
// (docs/overlay.md): frame i's entry comes from the line whose "frame" is
// i; "observed" and "completed" are arrays of joint names. A frame without
// a line, or a line without either array, has no states (hasStates false).
// Throws std::runtime_error naming the file and line for malformed JSON,
// a missing "frame", or a joint the skeleton does not have.
struct LoggedFrame {
    bool hasStates = false;
    std::vector<SegmentState> states;  // one per joint when hasStates
};
std::vector<LoggedFrame> loadTrackLog(const std::string &path, const Skeleton &skeleton);

// Tiles in rows of `columns`, each with its label drawn in its top-left
// corner, separated by 4 dark pixels. All tiles must have one size.
RgbImage contactSheet(const std::vector<RgbImage> &tiles, const std::vector<std::string> &labels, int columns);

// --- The joint-angle plot ----------------------------------------------

// The values of joint's rotation channel about axis (0 x, 1 y, 2 z) in every
// frame, degrees, unwrapped so that consecutive frames differ by less
// than 180°. Throws naming the joint when it has no such channel.
std::vector<double> rotationChannelSeries(const Motion &motion, int joint, int axis);
// The frames in which joint is listed in occlusion.json, as time spans
// (frame i covers [(i − ½)/fps, (i + ½)/fps]), merged.
std::vector<ShadedInterval> hiddenIntervals(const OcclusionTruth &truth, int joint, double fps);

}  // namespace eigentrack::host
