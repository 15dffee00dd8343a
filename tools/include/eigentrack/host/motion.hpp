#pragma once
// A whole BVH motion in memory, for host tools: the skeleton and every frame
// of channel values (degrees and skeleton units, in the file's channel
// order). Reading and writing go through the core's BvhReader/BvhWriter.

#include <string>
#include <vector>

#include "eigentrack/skeleton.hpp"

namespace eigentrack::host {

struct Motion {
    Skeleton skeleton;
    double frameTime = 1.0 / 30.0;  // seconds, as in the file's "Frame Time:"
    std::vector<std::vector<double>> frames;  // each skeleton.channelCount() values

    int frameCount() const { return static_cast<int>(frames.size()); }
    // Frames per second. BVH files store a rounded 1/N (CMU's ".0083333"),
    // so a rate within 1e-4 (relative) of a whole number is that number.
    double fps() const;
};

// Throws std::runtime_error with the core's message ("walk.bvh:12:5: ...").
Motion loadMotion(const std::string &path);
// Throws std::runtime_error when a frame has the wrong number of values or
// the file cannot be written.
void saveMotion(const std::string &path, const Motion &motion);

// The same motion sampled at a new frame rate, over the same time span
// (frame k at time k / fps, up to the last source frame). Positions are
// interpolated linearly, rotations by slerp of the joints' quaternions;
// Euler angles are chosen nearest to the nearer source frame, so a sample
// that falls on a source frame reproduces it and angles are as continuous as
// the source's. Joints with one or two rotation channels interpolate their
// angles linearly. Throws std::invalid_argument unless fps > 0.
Motion resampleMotion(const Motion &motion, double fps);

// fileOrFolder itself when it is a file, else every *.bvh file below the
// folder (recursively, any letter case of the extension), sorted by path.
// Throws std::runtime_error when the path does not exist.
std::vector<std::string> listBvhFiles(const std::string &fileOrFolder);

}  // namespace eigentrack::host
