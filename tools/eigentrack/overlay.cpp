// eigentrack overlay: the tracked body drawn over the frames of a sequence
// (colour Y4M), a PNG contact sheet, and the plot of one joint angle over
// time with the occlusion windows shaded (docs/overlay.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/host/cli.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/occlusion.hpp"
#include "eigentrack/host/overlay.hpp"
#include "eigentrack/host/plot.hpp"
#include "eigentrack/host/png.hpp"
#include "eigentrack/pose.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/y4m.hpp"

namespace eigentrack::cli {
namespace {

namespace fs = std::filesystem;

void check(const Status &status)
{
    if (!status.isOk()) throw std::runtime_error(status.message());
}

// "N" (that many frames, evenly spread) or "A,B,C" (those frames).
std::vector<int> sheetFrames(const std::string &text, int frameCount)
{
    std::vector<int> frames;
    if (text.find(',') == std::string::npos) {
        char *end = nullptr;
        const long n = std::strtol(text.c_str(), &end, 10);
        if (text.empty() || *end || n < 1 || n > 64)
            throw std::runtime_error("--sheet-frames must be a count from 1 to 64 or a list of frames, not '" + text +
                                     "'");
        for (long i = 0; i < n; ++i)
            frames.push_back(n == 1 ? 0 : static_cast<int>(std::lround(i * (frameCount - 1.0) / (n - 1))));
        frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
        return frames;
    }
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        const std::string item = text.substr(start, comma - start);
        char *end = nullptr;
        const long f = std::strtol(item.c_str(), &end, 10);
        if (item.empty() || *end || f < 0 || f >= frameCount)
            throw std::runtime_error("--sheet-frames: '" + item + "' is not a frame from 0 to " +
                                     std::to_string(frameCount - 1));
        frames.push_back(static_cast<int>(f));
        start = comma + 1;
    }
    return frames;
}

int parseAxis(const std::string &name)
{
    if (name == "x") return 0;
    if (name == "y") return 1;
    if (name == "z") return 2;
    throw std::runtime_error("--plot-axis must be x, y or z, not '" + name + "'");
}

void jointAnglePlot(const std::string &png, const host::Motion &truth, const host::Motion &tracked,
                    const std::vector<host::LoggedFrame> &log, const host::OcclusionTruth *occlusion,
                    const std::string &jointName, int axis, double fps)
{
    const int joint = truth.skeleton.find(jointName.c_str());
    if (joint < 0) throw std::runtime_error("--plot-joint: the skeleton has no joint '" + jointName + "'");
    const std::vector<double> truthAngles = host::rotationChannelSeries(truth, joint, axis);
    const std::vector<double> trackedAngles = host::rotationChannelSeries(tracked, joint, axis);
    const int n = static_cast<int>(std::min(truthAngles.size(), trackedAngles.size()));
    host::PlotSeries truthSeries{"truth", {}, {}}, trackedSeries{"tracked", {}, {}},
        completedSeries{"completed (track log)", {}, {}};
    bool anyCompleted = false;
    for (int f = 0; f < n; ++f) {
        const double t = f / fps;
        truthSeries.x.push_back(t);
        truthSeries.y.push_back(truthAngles[f]);
        trackedSeries.x.push_back(t);
        trackedSeries.y.push_back(trackedAngles[f]);
        const bool completed = f < static_cast<int>(log.size()) && log[f].hasStates &&
                               log[f].states[joint] == host::SegmentState::Completed;
        anyCompleted = anyCompleted || completed;
        completedSeries.x.push_back(t);
        completedSeries.y.push_back(completed ? trackedAngles[f] : std::nan(""));
    }
    std::vector<host::PlotSeries> series = {truthSeries, trackedSeries};
    if (anyCompleted) series.push_back(completedSeries);
    std::vector<host::ShadedInterval> shaded;
    if (occlusion) shaded = host::hiddenIntervals(*occlusion, joint, fps);
    const std::string axisName(1, "xyz"[axis]);
    host::plotLines(png, jointName + " rotation about " + axisName + " (BVH " + std::string(1, "XYZ"[axis]) +
                             "rotation channel)",
                    "time (s)", "angle (deg)", series, shaded, "hidden (occlusion.json)");
}

int run(int argc, char **argv)
{
    host::CommandLine cl("overlay",
                         "Draws the tracked body over the frames of a sequence: capsule outlines in green where the\n"
                         "track log says a segment was observed, magenta where it was completed, cyan where it says\n"
                         "nothing. Writes a colour Y4M (C420jpeg), optionally a PNG contact sheet of a few frames and\n"
                         "a plot of one joint angle over time (truth, tracked, completed) with the frames in which\n"
                         "occlusion.json lists that joint shaded.");
    cl.option("sequence", "sequence folder: video.y4m, camera.json, shape.json, truth.bvh (required)")
        .option("tracked", "tracked motion, BVH with the skeleton of truth.bvh (required)")
        .option("log", "JSON-lines log of eigentrack track (per-frame \"observed\" and \"completed\" joints)")
        .option("out", "overlay video, colour Y4M (required unless only --sheet or --plot is wanted)")
        .flag("truth", "also draw the true skeleton, one pixel wide in white")
        .option("thickness", "line width of the outlines, pixels", "1")
        .option("sheet", "also write a PNG contact sheet")
        .option("sheet-frames", "frames on the sheet: a count (evenly spread) or a list A,B,C", "6")
        .option("sheet-columns", "frames per row of the sheet", "3")
        .option("plot", "also write a PNG plot of one joint angle over time (needs gnuplot)")
        .option("plot-joint", "joint of the plot (BVH name, e.g. LeftHip or UpperLeg_L)")
        .option("plot-axis", "rotation channel of the plot: x, y or z", "x");
    if (!cl.parse(argc, argv)) return cl.helpShown() ? 0 : 2;
    if (!cl.has("sequence")) throw std::runtime_error("--sequence is required (see --help)");
    if (!cl.has("tracked")) throw std::runtime_error("--tracked is required (see --help)");
    if (!cl.has("out") && !cl.has("sheet") && !cl.has("plot"))
        throw std::runtime_error("nothing to write: give --out, --sheet or --plot");
    if (cl.has("plot") != cl.has("plot-joint")) throw std::runtime_error("--plot and --plot-joint go together");
    const int axis = parseAxis(cl.get("plot-axis"));
    const int thickness = cl.getInt("thickness");
    if (thickness < 1 || thickness > 8) throw std::runtime_error("--thickness must be 1 to 8");
    const int columns = cl.getInt("sheet-columns");
    if (columns < 1 || columns > 16) throw std::runtime_error("--sheet-columns must be 1 to 16");

    const fs::path dir = cl.get("sequence");
    const host::Motion truth = host::loadMotion((dir / "truth.bvh").string());
    const host::Motion tracked = host::loadMotion(cl.get("tracked"));
    const Skeleton &skeleton = truth.skeleton;
    if (tracked.skeleton.jointCount() != skeleton.jointCount() ||
        tracked.skeleton.channelCount() != skeleton.channelCount())
        throw std::runtime_error(cl.get("tracked") + ": its skeleton is not that of " + (dir / "truth.bvh").string());
    Expected<Camera> camera = loadCamera((dir / "camera.json").string().c_str());
    check(camera.status());
    Expected<BodyShape> shape = loadShape((dir / "shape.json").string().c_str(), skeleton);
    check(shape.status());
    if (cl.has("plot-joint") && skeleton.find(cl.get("plot-joint").c_str()) < 0)
        throw std::runtime_error("--plot-joint: the skeleton has no joint '" + cl.get("plot-joint") + "'");
    std::vector<host::LoggedFrame> log;
    if (cl.has("log")) log = host::loadTrackLog(cl.get("log"), skeleton);
    std::unique_ptr<host::OcclusionTruth> occlusion;
    if (fs::exists(dir / "occlusion.json"))
        occlusion = std::make_unique<host::OcclusionTruth>(host::loadOcclusion((dir / "occlusion.json").string(), skeleton));

    Y4mReader video;
    check(video.open((dir / "video.y4m").string().c_str()));
    if (video.width() != camera->width || video.height() != camera->height)
        throw std::runtime_error((dir / "video.y4m").string() + ": frames are " + std::to_string(video.width()) + "x" +
                                 std::to_string(video.height()) + ", camera.json says " +
                                 std::to_string(camera->width) + "x" + std::to_string(camera->height));
    const int videoFrames = video.frameCount();
    const int frames = std::min(videoFrames < 0 ? tracked.frameCount() : videoFrames, tracked.frameCount());
    if (frames < 1) throw std::runtime_error("no frame to draw: the video or the tracked motion is empty");
    if (videoFrames >= 0 && videoFrames != tracked.frameCount())
        std::fprintf(stderr, "eigentrack overlay: the video has %d frames, the tracked motion %d; drawing %d\n",
                     videoFrames, tracked.frameCount(), frames);

    const std::vector<int> onSheet = cl.has("sheet") ? sheetFrames(cl.get("sheet-frames"), frames) : std::vector<int>();
    const int w = camera->width, h = camera->height;
    Y4mWriter out;
    if (cl.has("out"))
        check(out.open(cl.get("out").c_str(), w, h, video.frameRateNum(), video.frameRateDen(), Y4mColour::Yuv420));
    int chromaWidth, chromaHeight;
    y4mChromaSize(Y4mColour::Yuv420, w, h, chromaWidth, chromaHeight);
    std::vector<std::uint8_t> luma(static_cast<std::size_t>(w) * h), y(luma.size());
    std::vector<std::uint8_t> u(static_cast<std::size_t>(chromaWidth) * chromaHeight), v(u.size());
    std::vector<host::RgbImage> tiles;
    std::vector<std::string> labels;
    host::OverlayStyle style;
    style.thickness = thickness;
    Pose pose = Pose::rest(skeleton), truePose = Pose::rest(skeleton);
    int completedFrames = 0;
    const bool drawFrames = cl.has("out") || !onSheet.empty();
    for (int f = 0; f < frames && drawFrames; ++f) {
        check(video.readFrame(ImageView<std::uint8_t>(luma.data(), w, h)));
        const bool sheet = std::find(onSheet.begin(), onSheet.end(), f) != onSheet.end();
        if (!cl.has("out") && !sheet) continue;
        host::RgbImage image = host::rgbFromGrey(luma.data(), w, h);
        if (cl.flagSet("truth") && f < truth.frameCount()) {
            poseFromChannels(skeleton, truth.frames[f].data(), truePose);
            host::drawSkeleton(image, *camera, skeleton, truePose, style.truth);
        }
        poseFromChannels(skeleton, tracked.frames[f].data(), pose);
        const bool logged = f < static_cast<int>(log.size()) && log[f].hasStates;
        if (logged && std::count(log[f].states.begin(), log[f].states.end(), host::SegmentState::Completed) > 0)
            ++completedFrames;
        host::drawBody(image, *camera, skeleton, *shape, pose, logged ? log[f].states : std::vector<host::SegmentState>(),
                       style);
        if (sheet) {
            tiles.push_back(image);
            labels.push_back(std::to_string(f));
        }
        if (cl.has("out")) {
            check(rgbToYuv(ImageView<const Rgb8>(image.pixels.data(), w, h), Y4mColour::Yuv420,
                           ImageView<std::uint8_t>(y.data(), w, h),
                           ImageView<std::uint8_t>(u.data(), chromaWidth, chromaHeight),
                           ImageView<std::uint8_t>(v.data(), chromaWidth, chromaHeight)));
            check(out.writeFrameYuv(ImageView<const std::uint8_t>(y.data(), w, h),
                                    ImageView<const std::uint8_t>(u.data(), chromaWidth, chromaHeight),
                                    ImageView<const std::uint8_t>(v.data(), chromaWidth, chromaHeight)));
        }
    }
    if (cl.has("out")) check(out.close());
    if (cl.has("sheet")) {
        const host::RgbImage sheet = host::contactSheet(tiles, labels, columns);
        host::writePng(cl.get("sheet"), sheet.width, sheet.height, 3, sheet.bytes());
    }
    if (cl.has("plot"))
        jointAnglePlot(cl.get("plot"), truth, tracked, log, occlusion.get(), cl.get("plot-joint"), axis,
                       video.frameRate());
    std::fprintf(stderr, "eigentrack overlay: %d frames%s%s%s; %s\n", frames,
                 cl.has("out") ? (" -> " + cl.get("out")).c_str() : "",
                 cl.has("sheet") ? (", sheet " + cl.get("sheet")).c_str() : "",
                 cl.has("plot") ? (", plot " + cl.get("plot")).c_str() : "",
                 log.empty() ? "no segment states (no --log, or it has no \"observed\"/\"completed\")"
                             : (std::to_string(completedFrames) + " frames with completed segments").c_str());
    return 0;
}

}  // namespace

int overlay(int argc, char **argv)
{
    try {
        return run(argc, argv);
    } catch (const std::exception &e) {
        return host::fail("overlay", e.what());
    }
}

}  // namespace eigentrack::cli
