#pragma once
// External occluders for the ground-truth renderer (docs/renderer.md,
// "Occluders"): textured boxes and panels that move in front of the body
// along their own paths, as a passing object hides part of a person.
//
// Their texture is deliberately strong (high-contrast stripes, checks or
// noise) so that a tracker that follows whatever moves coherently is drawn
// off the body. The tracker is never told about them: only occlusion.json
// records what they hid.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "eigentrack/camera.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/shape.hpp"

namespace eigentrack::host {

enum class OccluderTexture {
    Stripes,  // vertical soft-edged stripes on the faces that face sideways, horizontal on the others
    Checks,   // soft-edged checkerboard
    Noise,    // value noise with features of period / 2
};

// A point of an occluder's path: where its centre is at a time.
struct OccluderKey {
    double seconds = 0;                               // from the first rendered frame
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(); // world coordinates and units
};

struct Occluder {
    std::string name;
    Eigen::Vector3d halfSize = Eigen::Vector3d::Constant(10);  // world units, along its own x, y, z
    double yawRad = 0;  // its x axis is world X turned by this about world Y (its y axis stays world Y)
    OccluderTexture texture = OccluderTexture::Stripes;
    double periodMm = 120;    // one stripe pair, one pair of checks, or twice the noise feature
    double brightness = 128;  // mean grey before shading
    double contrast = 100;    // grey levels either side of it
    // Linear between keys, held before the first and after the last; at
    // least one key.
    std::vector<OccluderKey> path;

    Eigen::Vector3d centreAt(double seconds) const;
};

// An occluder where it is at one instant: a box.
struct PlacedOccluder {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // its axes in world coordinates (columns)
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    Eigen::Vector3d halfSize = Eigen::Vector3d::Zero();
};

PlacedOccluder placeOccluder(const Occluder &occluder, double seconds);

// Smallest t > tMin where origin + t·direction enters the box (slab
// method). normal receives the outward normal of the face hit, local the
// hit point in the box's own frame (origin at its centre).
bool intersectRayBox(const Eigen::Vector3d &origin, const Eigen::Vector3d &direction, const PlacedOccluder &box,
                     double tMin, double &t, Eigen::Vector3d *normal = nullptr, Eigen::Vector3d *local = nullptr);

// --- Presets: a panel that crosses in front of a body part ---------------

// "PART:BEGIN-END[:TEXTURE]" from the command line, e.g. "left-leg:2-4" or
// "both-legs:2.5-4.5:checks"; PART is a body mask name (body_parts.hpp).
struct OccluderPreset {
    std::string part;                 // left-arm, right-arm, left-leg, right-leg, both-arms, both-legs, head-neck
    double beginSeconds = 0;          // the part is hidden from here ...
    double endSeconds = 0;            // ... to here
    OccluderTexture texture = OccluderTexture::Stripes;
    double periodMm = 120;
    double brightness = 128;
    double contrast = 100;
    bool fromRight = false;           // enters from the image's right (default: from the left)
    double transitSeconds = 0.5;      // time to slide in from outside the image, and out again
    double gapMm = 150;               // between the panel's back and the part's nearest point
    double marginMm = 20;             // panel edge beyond the part's image, each side
    double thicknessMm = 30;
};

// Throws std::runtime_error naming the text and what is wrong.
OccluderPreset parseOccluderPreset(const std::string &text);
OccluderTexture parseOccluderTexture(const std::string &name);
const char *occluderTextureName(OccluderTexture texture);

// The panel of a preset for this rendered window (motion at fps, frame i
// at i / fps seconds) and camera: vertical, facing the camera's horizontal
// view direction, in front of the part's nearest point over [begin, end]
// by gapMm, wide and tall enough to cover every ray to the part's capsules
// in those frames while it moves linearly (least squares to the part's
// image centre) across them; it reaches down to the floor when the part
// comes within 300 mm of it. Before begin it slides in from outside the
// image, after end out of the other side. Throws std::runtime_error when
// the window holds none of the frames or the part is behind the camera.
Occluder presetOccluder(const OccluderPreset &preset, const BodyShape &shape, const Motion &motion, double fps,
                        const Camera &camera, double floorHeight);

// --- Occluder spec files (docs/renderer.md, "Occluder files") -------------

// A file's occluders: explicit boxes, and presets resolved later by
// presetOccluder. Errors name the file, line, column and member.
struct OccluderSpec {
    std::vector<Occluder> boxes;
    std::vector<OccluderPreset> presets;
};
OccluderSpec loadOccluderSpec(const std::string &path);
// Writes explicit boxes in the format loadOccluderSpec reads, numbers in
// their shortest exact form (the render folder's occluders.json).
void saveOccluders(const std::string &path, const std::vector<Occluder> &occluders);

}  // namespace eigentrack::host
