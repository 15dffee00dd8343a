#pragma once
// Placing a static camera so that a whole motion clip is in view
// (docs/renderer.md, "Framing").

#include <Eigen/Core>
#include <vector>

#include "eigentrack/camera.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/shape.hpp"

namespace eigentrack::host {

// Where a clip's body goes, over all its frames (world units, Y up).
struct MotionExtent {
    Eigen::Vector3d hipCentre = Eigen::Vector3d::Zero();  // centre of the hip trajectory's bounding box
    double hipHeight = 0;                                 // mean hip height
    double floorHeight = 0;                               // lowest capsule point over the clip
    double bodyHeight = 0;                                // median over frames of the body's vertical extent
    // The person's mean facing direction (horizontal, unit): left × up, with
    // left from joints named Left*/*_L/L* versus Right*/*_R/R*; +Z when the
    // names tell nothing.
    Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
    // Every capsule end sphere of every frame used (centre, radius), for fitting.
    std::vector<Eigen::Vector4d> spheres;
};

// Measures the clip with its capsules. The hip is the first joint with two
// or more children (CMU and Bandai "Hips"). Long clips are subsampled to at
// most maxFrames frames, evenly.
MotionExtent measureMotion(const BodyShape &shape, const Motion &motion, int maxFrames = 600);

struct FramingOptions {
    double distanceMm = 4000;   // horizontal distance from the hip centre
    double azimuthDeg = 0;      // 0: in front of the person, 90: at their left, 180: behind
    double heightMm = -1;       // camera height above the floor; < 0: chest height (hips + 350 mm)
    double focalPx = 0;         // > 0: this focal length
    double personHeightPx = 0;  // > 0: focal length making the body about this many pixels tall
    double marginFraction = 0.05;  // otherwise fit every frame, keeping this fraction of each side free
};

// A static camera looking horizontally at the hip centre (square pixels,
// principal point at the image centre). Throws std::runtime_error when the
// body comes within reach of the camera (choose a larger distance).
Camera frameCameraForMotion(const BodyShape &shape, const Motion &motion, int width, int height,
                            const FramingOptions &options = {});
Camera frameCamera(const MotionExtent &extent, double mmPerUnit, int width, int height,
                   const FramingOptions &options = {});

}  // namespace eigentrack::host
