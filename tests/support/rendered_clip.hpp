#pragma once
// A motion clip rendered into memory, the way `eigentrack render` renders a
// sequence with its defaults (default shape, automatic framing, floor and
// wall placed from the clip), for tests and benchmarks that drive the
// tracker without files. Header-only: the allocation checks compile it into
// executables whose core is built with different Eigen settings.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "eigentrack/host/framing.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/renderer.hpp"
#include "eigentrack/pose.hpp"
#include "eigentrack/shape.hpp"

namespace eigentrack::test {

struct RenderedClip {
    host::Motion motion;  // the rendered frames' truth, resampled to the clip's rate
    BodyShape shape;
    Camera camera;
    std::vector<std::vector<std::uint8_t>> frames;  // luma, camera.width × camera.height each

    int frameCount() const { return static_cast<int>(frames.size()); }
    ImageView<const std::uint8_t> frame(int i) const
    {
        return ImageView<const std::uint8_t>(frames[i].data(), camera.width, camera.height);
    }
    Pose truth(int i) const
    {
        Pose pose = Pose::rest(motion.skeleton);
        poseFromChannels(motion.skeleton, motion.frames[i].data(), pose);
        return pose;
    }
};

// The first frameCount frames of bvhPath at fps, width × height. From frame
// stepFrame on (when ≥ 0) the person is seen stepMm further along the
// camera's x axis, a jump no tracker follows; motion keeps the steps-free
// truth.
inline RenderedClip renderClip(const std::string &bvhPath, double fps, int frameCount, int width, int height,
                               int stepFrame = -1, double stepMm = 0.0)
{
    RenderedClip clip;
    clip.motion = host::resampleMotion(host::loadMotion(bvhPath), fps);
    if (clip.motion.frameCount() > frameCount) clip.motion.frames.resize(frameCount);
    clip.shape = defaultShape(clip.motion.skeleton);
    clip.camera = host::frameCameraForMotion(clip.shape, clip.motion, width, height);

    const host::MotionExtent extent = host::measureMotion(clip.shape, clip.motion);
    host::RenderOptions options;
    options.floorHeight = extent.floorHeight;
    // As `eigentrack render`: the wall stands 2.5 m behind the person.
    const Eigen::Vector3d toPerson = extent.hipCentre - clip.camera.centre();
    options.wallDistanceMm = std::hypot(toPerson.x(), toPerson.z()) * clip.shape.mmPerUnit + 2500.0;
    const host::Renderer renderer(clip.motion.skeleton, clip.shape, clip.camera, options);
    clip.frames.resize(clip.motion.frames.size());
    const Eigen::Vector3d step = clip.camera.R.transpose() * Eigen::Vector3d(stepMm / clip.shape.mmPerUnit, 0, 0);
    for (int i = 0; i < clip.frameCount(); ++i) {
        Pose seen = clip.truth(i);
        // Joint 0 is the BVH's ROOT, translated in the world.
        if (stepFrame >= 0 && i >= stepFrame) seen.translation[0] += step;
        renderer.render(seen, i, clip.frames[i]);
    }
    return clip;
}

}  // namespace eigentrack::test
