#pragma once
// The image border as an occluder (docs/renderer.md, "Cutting the frame"):
// a static camera framed so that a body part leaves the image over a time
// window (legs out of the bottom as a person comes close, an arm out of the
// side as it points).
//
// The camera stays static, as camera.json and the tracker require: only
// its focal length is chosen, so the part is cut exactly when the person's
// own motion carries it past the border. A motion that stays in place
// cannot be cut for a window only; the fit then says how many frames
// outside the window are cut as well.

#include <string>

#include "eigentrack/camera.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/shape.hpp"

namespace eigentrack::host {

enum class ImageEdge { Bottom, Top, Left, Right };

struct FrameCut {
    ImageEdge edge = ImageEdge::Bottom;
    std::string part;  // a body mask name (body_parts.hpp): both-legs, left-arm, ...
    double beginSeconds = 0;
    double endSeconds = 0;
};

// "EDGE:PART:BEGIN-END", e.g. "bottom:both-legs:11-14". Throws
// std::runtime_error naming the text and what is wrong.
FrameCut parseFrameCut(const std::string &text);
const char *imageEdgeName(ImageEdge edge);

struct FrameCutFit {
    Camera camera;          // the base camera with the fitted focal length
    int windowFrames = 0;   // rendered frames in [begin, end]
    int windowCut = 0;      // of them, those where every joint of the part is out of frame
    int otherFrames = 0;    // the frames outside the window
    int otherCut = 0;       // of them, those where every joint of the part is out of frame
    int otherTouched = 0;   // of them, those where some joint of the part is out of frame
};

// Keeps the base camera's pose and principal point and sets fx = fy so
// that as many frames as possible agree with the cut: in the window, more
// than half of the axis of every capsule of the part lies beyond the edge
// (occlusion.json's out-of-frame rule, with 2% to spare); outside it, not
// all of them are (the part's far end may leave earlier than the rest). Of equally good focal lengths, the
// shortest (the widest view). Throws std::runtime_error when the window
// holds no frame or no focal length cuts the part in any of its frames
// (the part never passes the optical axis toward that edge: move the camera).
FrameCutFit fitFrameCut(const FrameCut &cut, const BodyShape &shape, const Motion &motion, double fps,
                        const Camera &base);

}  // namespace eigentrack::host
