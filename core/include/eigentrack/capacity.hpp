#pragma once
// Every compile-time capacity of eigentrack lives here, so that the memory a
// build needs can be read off one page. Data entering the core is checked
// against these limits where it enters; nothing is truncated silently.

#include <cstddef>

namespace eigentrack {

// Skeleton (BVH hierarchy). End sites are stored with their joint, not as joints.
inline constexpr int kMaxJoints = 64;
inline constexpr int kMaxJointNameLength = 48;  // including the terminating NUL
inline constexpr int kMaxChannelsPerJoint = 6;
inline constexpr int kMaxChannels = kMaxJoints * kMaxChannelsPerJoint;

// Pose parameters: 3 root translation + 3 per free rotating joint (root included).
inline constexpr int kMaxPoseParams = 96;
// Longest kinematic chain from the pose root to a leaf, in joints.
inline constexpr int kMaxChainLength = 16;

// Posture eigenbasis: the pose vector without the root (3 per joint).
inline constexpr int kMaxPostureJoints = 30;
inline constexpr int kMaxPostureParams = 3 * kMaxPostureJoints;
// Free text carried in a basis file (training provenance).
inline constexpr int kMaxBasisProvenance = 1024;

// Body volume.
inline constexpr int kMaxCapsules = 48;

// Tracking.
inline constexpr int kMaxFeaturePoints = 1536;
// Body-fixed candidate points on the capsule surfaces, from which each
// frame's feature points are chosen.
inline constexpr int kMaxSurfaceSamples = 4096;
// Silhouette (occluding-contour) points per frame.
inline constexpr int kMaxContourPoints = 512;
// Parameters one body point depends on: root translation + its chain.
inline constexpr int kMaxChainParams = 3 + 3 * kMaxChainLength;
inline constexpr int kMaxPyramidLevels = 4;
// The brightness terms' optional band-pass (TrackerConfig::bandPass)
// subtracts the level this many below each tracked one, so a pyramid holds
// up to that many more levels than are tracked (a few KiB at 640 × 480).
inline constexpr int kBandPassLevelOffset = 2;
inline constexpr int kMaxPyramidBuildLevels = kMaxPyramidLevels + kBandPassLevelOffset;
inline constexpr int kMaxImageWidth = 640;
inline constexpr int kMaxImageHeight = 480;
inline constexpr std::size_t kMaxImagePixels =
    static_cast<std::size_t>(kMaxImageWidth) * kMaxImageHeight;
// Groups of foreground columns a lost body is placed on (re-acquisition).
inline constexpr int kMaxReacquireBlobs = 3;
// Where occluders were seen, in cells of this many pixels square.
inline constexpr int kOccluderCellPx = 4;
inline constexpr std::size_t kMaxOccluderCells =
    static_cast<std::size_t>(kMaxImageWidth / kOccluderCellPx) * (kMaxImageHeight / kOccluderCellPx);

// Text input: longest line accepted by the BVH and JSON readers, and the
// largest JSON document (camera.json, shape.json, configuration files).
inline constexpr int kMaxLineLength = 16384;
inline constexpr int kMaxJsonBytes = 64 * 1024;
inline constexpr int kMaxJsonTokens = 2048;
// Deepest nesting of JSON arrays and objects (the reader recurses once per level).
inline constexpr int kMaxJsonDepth = 32;

// Human-readable error messages carried by Status.
inline constexpr int kMaxStatusMessage = 256;

}  // namespace eigentrack
