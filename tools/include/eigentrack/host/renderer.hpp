#pragma once
// The ground-truth renderer: an articulated body of textured capsules in
// front of a static, textured room, seen by a pinhole camera (docs/renderer.md).
//
// Every pixel is ray cast: the camera ray is intersected exactly with every
// capsule (the core's intersectRayCapsule: cylinder clipped to the segment
// plus two sphere caps) in world coordinates, the nearest hit wins, and n × n samples per pixel
// anti-alias the silhouettes and the texture. Each capsule carries its own
// solid texture fixed in its joint's frame, so texture features move
// rigidly with the body and give the tracker image gradients on every limb.
// Optional external occluders (occluder.hpp), boxes with their own paths,
// are ray cast with the body and drawn in depth order against it, the wall
// and the floor.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "eigentrack/camera.hpp"
#include "eigentrack/host/occluder.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/pose.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/skeleton.hpp"

namespace eigentrack::host {

enum class Lighting {
    Fixed,        // one directional light from above and behind the camera, soft ambient
    Orientation,  // grazing light from the side, little ambient, specular highlights:
                  // a limb's brightness changes strongly as it turns
    Moving,       // a directional light circling the person over time
};

enum class BackgroundTexture {
    Noise,  // band-limited value noise on wall and floor
    Tiles,  // soft-edged tiles plus faint noise
    Flat,   // uniform: no background gradients at all
};

struct RenderOptions {
    std::uint32_t seed = 1;            // sensor noise; frame i uses a seed derived from (seed, i)
    std::uint32_t textureSeed = 0;     // which textures and albedos the capsules get
    double noiseSigma = 2.0;           // Gaussian sensor noise, grey levels
    double blurSigma = 0.0;            // Gaussian optical blur, pixels (0: none)
    Lighting lighting = Lighting::Fixed;
    double lightPeriodFrames = 120;    // Lighting::Moving: frames per turn of the light
    double contrast = 1.0;             // grey g becomes 128 + contrast·(g − 128), before noise
    // A camera's automatic exposure at work: every grey of frame i is
    // multiplied by 1 + exposureDrift·sin(2π·i / exposurePeriodFrames),
    // after the contrast and before blur and noise.
    double exposureDrift = 0.0;
    double exposurePeriodFrames = 150;
    double textureContrast = 40;       // amplitude of the body texture around each albedo, grey levels
    double textureScale = 1.0;         // multiplies the texture's feature size (60 mm and 30 mm octaves)
    BackgroundTexture background = BackgroundTexture::Noise;
    double backgroundBrightness = 110; // mean grey of the wall; the floor is 0.8 of it
    double backgroundContrast = 30;    // amplitude of the background texture, grey levels
    bool floor = true;                 // a floor plane at floorHeight (world Y up)
    double floorHeight = 0;            // world units
    double wallDistanceMm = 6500;      // the wall's distance from the camera, along the horizontal view direction
    int samplesPerAxis = 3;            // n × n samples per pixel on the body and the occluders
    double framesPerSecond = 30;       // frame i is at i / framesPerSecond seconds on the occluders' paths
};

// segmentId of a pixel where an occluder is seen by most samples.
inline constexpr std::int16_t kOccluderPixel = -2;

// What the camera saw of one capsule in one frame, for occlusion ground truth.
struct CapsuleCoverage {
    int samples = 0;         // samples whose ray meets the capsule, other capsules ignored
    int visibleSamples = 0;  // samples where it is the nearest surface
    int occludedSamples = 0; // samples where an occluder is nearer than it (whatever else is)
    double inFrame = 0;      // fraction of its axis that projects inside the image
    double visibleFraction() const { return samples > 0 ? static_cast<double>(visibleSamples) / samples : 0.0; }
};

class Renderer {
public:
    // The background is rendered once here: the camera never moves.
    Renderer(const Skeleton &skeleton, const BodyShape &shape, const Camera &camera,
             const RenderOptions &options = {}, const std::vector<Occluder> &occluders = {});

    // Renders one frame into luma (width·height bytes, row-major). Optional
    // ground truth per pixel: segmentId = index of the capsule seen by most
    // of the pixel's samples (-1: background, kOccluderPixel: an occluder);
    // depth = camera z of that surface's nearest sample (+infinity on the
    // background); coverage = one entry per capsule of the shape.
    void render(const Pose &pose, int frameIndex, std::vector<std::uint8_t> &luma,
                std::vector<std::int16_t> *segmentId = nullptr, std::vector<float> *depth = nullptr,
                std::vector<CapsuleCoverage> *coverage = nullptr) const;

    const Camera &camera() const { return camera_; }
    const RenderOptions &options() const { return options_; }
    const std::vector<Occluder> &occluders() const { return occluders_; }
    // The noiseless, unblurred background in grey levels (before contrast).
    const std::vector<float> &background() const { return background_; }
    // Albedo (mean grey) of capsule i's texture.
    double albedo(int capsule) const { return albedo_[capsule]; }

private:
    struct PlacedCapsule;

    void renderBackground();
    double backgroundShade(const Eigen::Vector3d &direction, const Eigen::Vector3d &wallNormal) const;
    double shadeOccluder(const Occluder &occluder, const Eigen::Vector3d &local, const Eigen::Vector3d &localNormal,
                         const Eigen::Vector3d &normal, const Eigen::Vector3d &lightDirection) const;
    double backgroundDistance(const Eigen::Vector3d &direction, const Eigen::Vector3d &wallNormal) const;
    double shadeBody(const PlacedCapsule &capsule, int capsuleIndex, const Eigen::Vector3d &direction,
                     double distance, const Eigen::Vector3d &normal, const Eigen::Vector3d &lightDirection) const;
    Eigen::Vector3d lightDirection(int frameIndex) const;
    void finish(std::vector<float> &image, int frameIndex, std::vector<std::uint8_t> &luma) const;

    Skeleton skeleton_;
    BodyShape shape_;
    Camera camera_;
    RenderOptions options_;
    double unitsPerMm_ = 0.1;
    Eigen::Vector3d cameraCentre_ = Eigen::Vector3d::Zero();
    std::vector<double> albedo_;
    std::vector<Eigen::Vector3d> textureOffset_;
    std::vector<float> background_;
    std::vector<Occluder> occluders_;
};

}  // namespace eigentrack::host
