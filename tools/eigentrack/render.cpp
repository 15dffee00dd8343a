// eigentrack render: a ground-truth sequence folder (docs/interfaces.md,
// docs/renderer.md) from BVH motion.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/host/cli.hpp"
#include "eigentrack/host/framing.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/occluder.hpp"
#include "eigentrack/host/occluder_border.hpp"
#include "eigentrack/host/occlusion.hpp"
#include "eigentrack/host/png.hpp"
#include "eigentrack/host/renderer.hpp"
#include "eigentrack/pose.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/y4m.hpp"

namespace eigentrack::cli {
namespace {

void check(const Status &status)
{
    if (!status.isOk()) throw std::runtime_error(status.message());
}

host::Lighting parseLighting(const std::string &name)
{
    if (name == "fixed") return host::Lighting::Fixed;
    if (name == "orientation") return host::Lighting::Orientation;
    if (name == "moving") return host::Lighting::Moving;
    throw std::runtime_error("--lighting must be fixed, orientation or moving, not '" + name + "'");
}

host::BackgroundTexture parseBackground(const std::string &name)
{
    if (name == "noise") return host::BackgroundTexture::Noise;
    if (name == "tiles") return host::BackgroundTexture::Tiles;
    if (name == "flat") return host::BackgroundTexture::Flat;
    throw std::runtime_error("--background must be noise, tiles or flat, not '" + name + "'");
}

Y4mColour parseColour(const std::string &name)
{
    if (name == "mono") return Y4mColour::Mono;
    if (name == "420jpeg") return Y4mColour::Yuv420;
    throw std::runtime_error("--colour must be mono or 420jpeg, not '" + name + "'");
}

// The Y4M "F" field for a rate such as 30 or 29.97.
void frameRateFraction(double fps, int &num, int &den)
{
    den = std::abs(fps - std::round(fps)) < 1e-9 ? 1 : 1000;
    num = static_cast<int>(std::lround(fps * den));
    const int g = std::gcd(num, den);
    num /= g;
    den /= g;
}

// Frames [start, start + count) of the motion resampled to fps.
host::Motion window(const host::Motion &source, double fps, double startSeconds, double seconds)
{
    host::Motion motion = host::resampleMotion(source, fps);
    const double duration = (motion.frameCount() - 1) / fps;
    const int first = static_cast<int>(std::lround(startSeconds * fps));
    char text[160];
    if (startSeconds < 0 || first >= motion.frameCount()) {
        std::snprintf(text, sizeof text, "--start-seconds %g is outside the clip (%.3f s long)", startSeconds,
                      duration);
        throw std::runtime_error(text);
    }
    int count = seconds > 0 ? static_cast<int>(std::lround(seconds * fps)) : motion.frameCount() - first;
    if (count < 1) count = 1;
    if (first + count > motion.frameCount()) {
        count = motion.frameCount() - first;
        std::fprintf(stderr, "eigentrack render: the clip has only %.3f s from --start-seconds; rendering %d frames\n",
                     count / fps, count);
    }
    motion.frames = std::vector<std::vector<double>>(motion.frames.begin() + first,
                                                     motion.frames.begin() + first + count);
    return motion;
}

int run(int argc, char **argv)
{
    host::CommandLine cl("render",
                         "Renders a ground-truth sequence folder from BVH motion: video.y4m, camera.json,\n"
                         "shape.json, truth.bvh (frame i of its MOTION is the pose in video frame i) and\n"
                         "occlusion.json (per frame, the joints hidden by the body, by an occluder or outside the\n"
                         "image); occluders.json when there are occluders.");
    cl.option("motion", "BVH clip to render (required)")
        .option("out", "output folder, created when missing (required)")
        .option("shape", "shape.json for the capsules (default: the documented default shape)")
        .option("camera", "camera.json to use instead of automatic framing (its size wins over --width/--height)")
        .option("width", "image width, pixels", "320")
        .option("height", "image height, pixels", "240")
        .option("fps", "frame rate of the video and of truth.bvh", "30")
        .option("start-seconds", "where the rendered window starts in the clip", "0")
        .option("seconds", "length of the window; 0 renders to the end of the clip", "10")
        .option("distance-m", "horizontal distance of the camera from the hip trajectory's centre", "4")
        .option("azimuth-deg", "view direction: 0 in front of the person, 90 at their left, 180 behind", "0")
        .option("camera-height-m", "camera height above the floor (default: chest height)")
        .option("focal-px", "focal length, pixels (default: fit the whole window in the image)")
        .option("person-height-px", "choose the focal length making the person about this many pixels tall")
        .option("noise", "Gaussian sensor noise, grey levels", "2")
        .option("blur", "Gaussian blur, sigma in pixels", "0")
        .option("lighting", "fixed | orientation (brightness follows limb orientation) | moving", "fixed")
        .option("light-period", "frames per turn of the moving light", "120")
        .option("contrast", "contrast around mid-grey (0.3: low contrast)", "1")
        .option("exposure-drift", "automatic exposure at work: frame gain 1 + A·sin(2π·frame / period)", "0")
        .option("exposure-period", "frames per cycle of --exposure-drift", "150")
        .option("texture-contrast", "body texture amplitude, grey levels", "40")
        .option("texture-scale", "body texture feature size, times 60 mm", "1")
        .option("texture-seed", "which textures and albedos the capsules get", "0")
        .option("background", "noise | tiles | flat", "noise")
        .option("background-brightness", "mean grey of the wall", "110")
        .option("background-contrast", "background texture amplitude, grey levels", "30")
        .flag("no-floor", "no floor plane: the wall fills the view")
        .option("samples", "samples per pixel along each axis (anti-aliasing)", "3")
        .option("seed", "sensor noise seed", "1")
        .option("colour", "video colour space: mono (Cmono) or 420jpeg (C420jpeg, grey chroma)", "mono")
        .option("preview", "also write the first frame as this PNG file")
        .option("occluder", "a panel hiding a body part over a window, PART:BEGIN-END[:TEXTURE] (seconds), "
                            "e.g. left-leg:2-4 (PART: left-arm, right-arm, left-leg, right-leg, both-arms, both-legs, "
                            "head-neck; TEXTURE: stripes, checks, noise); repeatable")
        .option("occluders", "occluder file (JSON: boxes with paths, or presets; docs/renderer.md)")
        .option("frame-cut", "choose the focal length so that a part leaves the image over a window, "
                             "EDGE:PART:BEGIN-END, e.g. bottom:both-legs:6-9 (EDGE: bottom, top, left, right)");
    if (!cl.parse(argc, argv)) return cl.helpShown() ? 0 : 2;
    if (!cl.has("motion")) throw std::runtime_error("--motion is required (see --help)");
    if (!cl.has("out")) throw std::runtime_error("--out is required (see --help)");
    const double fps = cl.getDouble("fps");
    if (!(fps > 0)) throw std::runtime_error("--fps must be positive");

    // Option values first, so that a typo fails before any work is done.
    host::RenderOptions options;
    options.seed = static_cast<std::uint32_t>(cl.getInt("seed"));
    options.textureSeed = static_cast<std::uint32_t>(cl.getInt("texture-seed"));
    options.noiseSigma = cl.getDouble("noise");
    options.blurSigma = cl.getDouble("blur");
    options.lighting = parseLighting(cl.get("lighting"));
    options.lightPeriodFrames = cl.getDouble("light-period");
    options.contrast = cl.getDouble("contrast");
    options.exposureDrift = cl.getDouble("exposure-drift");
    options.exposurePeriodFrames = cl.getDouble("exposure-period");
    if (!(options.exposureDrift >= 0 && options.exposureDrift < 1) || !(options.exposurePeriodFrames > 0))
        throw std::runtime_error("--exposure-drift must be 0 to below 1 and --exposure-period positive");
    options.textureContrast = cl.getDouble("texture-contrast");
    options.textureScale = cl.getDouble("texture-scale");
    options.background = parseBackground(cl.get("background"));
    options.backgroundBrightness = cl.getDouble("background-brightness");
    options.backgroundContrast = cl.getDouble("background-contrast");
    options.floor = !cl.flagSet("no-floor");
    options.samplesPerAxis = cl.getInt("samples");
    if (options.noiseSigma < 0 || options.blurSigma < 0 || !(options.textureScale > 0))
        throw std::runtime_error("--noise and --blur must not be negative, --texture-scale must be positive");
    if (options.samplesPerAxis < 1 || options.samplesPerAxis > 8)
        throw std::runtime_error("--samples must be 1 to 8");
    const Y4mColour colour = parseColour(cl.get("colour"));
    std::vector<host::OccluderPreset> presets;
    for (const std::string &text : cl.getAll("occluder")) presets.push_back(host::parseOccluderPreset(text));
    std::vector<host::Occluder> occluders;
    if (cl.has("occluders")) {
        const host::OccluderSpec spec = host::loadOccluderSpec(cl.get("occluders"));
        occluders = spec.boxes;
        presets.insert(presets.end(), spec.presets.begin(), spec.presets.end());
    }
    const bool frameCut = cl.has("frame-cut");
    host::FrameCut cut;
    if (frameCut) {
        cut = host::parseFrameCut(cl.get("frame-cut"));
        if (cl.has("focal-px") || cl.has("person-height-px"))
            throw std::runtime_error("--frame-cut chooses the focal length: leave out --focal-px and --person-height-px");
    }

    const host::Motion source = host::loadMotion(cl.get("motion"));
    const Skeleton &skeleton = source.skeleton;
    BodyShape shape;
    if (cl.has("shape")) {
        Expected<BodyShape> loaded = loadShape(cl.get("shape").c_str(), skeleton);
        check(loaded.status());
        shape = *loaded;
    } else {
        shape = defaultShape(skeleton);
    }
    const host::Motion motion = window(source, fps, cl.getDouble("start-seconds"), cl.getDouble("seconds"));
    const host::MotionExtent extent = host::measureMotion(shape, motion);

    Camera camera;
    if (cl.has("camera")) {
        Expected<Camera> loaded = loadCamera(cl.get("camera").c_str());
        check(loaded.status());
        camera = *loaded;
    } else {
        host::FramingOptions framing;
        framing.distanceMm = 1000 * cl.getDouble("distance-m");
        framing.azimuthDeg = cl.getDouble("azimuth-deg");
        if (cl.has("camera-height-m")) framing.heightMm = 1000 * cl.getDouble("camera-height-m");
        if (cl.has("focal-px")) framing.focalPx = cl.getDouble("focal-px");
        if (cl.has("person-height-px")) framing.personHeightPx = cl.getDouble("person-height-px");
        // The cut chooses the focal length; fitting the whole window first
        // could refuse a view the cut does not need.
        if (frameCut) framing.focalPx = 1;
        const int width = cl.getInt("width"), height = cl.getInt("height");
        if (width < 8 || height < 8 || width > 8192 || height > 8192)
            throw std::runtime_error("the image size " + std::to_string(width) + "x" + std::to_string(height) +
                                     " is out of range (8 to 8192)");
        camera = host::frameCamera(extent, shape.mmPerUnit, width, height, framing);
    }

    host::FrameCutFit cutFit;
    if (frameCut) {
        cutFit = host::fitFrameCut(cut, shape, motion, fps, camera);
        camera = cutFit.camera;
    }
    for (const host::OccluderPreset &preset : presets)
        occluders.push_back(host::presetOccluder(preset, shape, motion, fps, camera, extent.floorHeight));

    options.floorHeight = extent.floorHeight;
    options.framesPerSecond = fps;
    // The wall stands 2.5 m behind the person, wherever the camera is.
    const Eigen::Vector3d toPerson = extent.hipCentre - camera.centre();
    options.wallDistanceMm = std::hypot(toPerson.x(), toPerson.z()) * shape.mmPerUnit + 2500.0;

    namespace fs = std::filesystem;
    const fs::path out = cl.get("out");
    std::error_code error;
    fs::create_directories(out, error);
    if (error) throw std::runtime_error(out.string() + ": cannot create the folder (" + error.message() + ")");
    check(saveCamera((out / "camera.json").string().c_str(), camera));
    check(saveShape((out / "shape.json").string().c_str(), skeleton, shape));
    host::saveMotion((out / "truth.bvh").string(), motion);
    std::error_code ignored;
    if (!occluders.empty()) host::saveOccluders((out / "occluders.json").string(), occluders);
    else fs::remove(out / "occluders.json", ignored);

    int fpsNum, fpsDen;
    frameRateFraction(fps, fpsNum, fpsDen);
    Y4mWriter video;
    check(video.open((out / "video.y4m").string().c_str(), camera.width, camera.height, fpsNum, fpsDen,
                     colour));

    const host::Renderer renderer(skeleton, shape, camera, options, occluders);
    const bool terminal = isatty(STDERR_FILENO);
    const auto started = std::chrono::steady_clock::now();
    host::OcclusionWriter occlusion((out / "occlusion.json").string(), host::OcclusionThresholds());
    std::vector<std::uint8_t> luma;
    std::vector<host::CapsuleCoverage> coverage;
    Pose pose = Pose::rest(skeleton);
    int occludedFrames = 0, outOfFrameFrames = 0;
    for (int i = 0; i < motion.frameCount(); ++i) {
        poseFromChannels(skeleton, motion.frames[i].data(), pose);
        renderer.render(pose, i, luma, nullptr, nullptr, &coverage);
        const std::vector<host::HiddenJoint> hidden = host::hiddenJoints(skeleton, shape, coverage);
        occlusion.writeFrame(skeleton, hidden);
        bool behindOccluder = false, outOfFrame = false;
        for (const host::HiddenJoint &h : hidden) {
            behindOccluder = behindOccluder || h.why == "occluder";
            outOfFrame = outOfFrame || h.why == "out-of-frame";
        }
        occludedFrames += behindOccluder;
        outOfFrameFrames += outOfFrame;
        check(video.writeFrame(ImageView<const std::uint8_t>(luma.data(), camera.width, camera.height)));
        if (i == 0 && cl.has("preview")) host::writePng(cl.get("preview"), camera.width, camera.height, 1, luma);
        if (terminal && (i % 10 == 9 || i + 1 == motion.frameCount()))
            std::fprintf(stderr, "\reigentrack render: frame %d/%d", i + 1, motion.frameCount());
    }
    check(video.close());
    occlusion.close();
    if (frameCut)
        std::fprintf(stderr,
                     "%seigentrack render: frame cut: %s out of the %s edge in %d of %d frames in %g-%g s, "
                     "and in %d of the %d others (partly in %d; focal %.1f px)\n",
                     terminal ? "\n" : "", cut.part.c_str(), host::imageEdgeName(cut.edge), cutFit.windowCut,
                     cutFit.windowFrames, cut.beginSeconds, cut.endSeconds, cutFit.otherCut, cutFit.otherFrames,
                     cutFit.otherTouched, camera.fx);
    if (!occluders.empty() || frameCut || outOfFrameFrames > 0)
        std::fprintf(stderr, "%seigentrack render: %d occluder(s); joints behind an occluder in %d frames, out of frame "
                     "in %d (occlusion.json)\n", terminal && !frameCut ? "\n" : "", static_cast<int>(occluders.size()),
                     occludedFrames, outOfFrameFrames);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::fprintf(stderr, "%seigentrack render: %d frames of %dx%d at %g fps in %.1f s (%.1f ms/frame) -> %s\n",
                 terminal ? "\n" : "", motion.frameCount(), camera.width, camera.height, fps, elapsed,
                 1000 * elapsed / motion.frameCount(), out.string().c_str());
    return 0;
}

}  // namespace

int render(int argc, char **argv)
{
    try {
        return run(argc, argv);
    } catch (const std::exception &e) {
        return host::fail("render", e.what());
    }
}

}  // namespace eigentrack::cli
