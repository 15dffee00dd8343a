// eigentrack track: runs the gradient tracker on recorded frames.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "eigentrack/bvh.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/basis_file.hpp"
#include "eigentrack/tracking_setup.hpp"
#include "eigentrack/gradient_tracker.hpp"
#include "eigentrack/posture_tracker.hpp"
#include "eigentrack/host/cli.hpp"
#include "eigentrack/json.hpp"
#include "eigentrack/host/joint_limits_io.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/pose_offset.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/y4m.hpp"

namespace eigentrack::cli {

namespace {

// The tracker and the frame buffer are megabytes: keep them off the stack.
struct TrackingSession {
    GradientTracker tracker;
    EigenBasis basis;
    PostureTracker posture;
    ImageBuffer<std::uint8_t, kMaxImagePixels> frame;
    Y4mReader video;
};

void check(const Status &status, const std::string &context = "")
{
    if (!status.isOk()) throw std::runtime_error(context.empty() ? status.message() : context + ": " + status.message());
}

TrackerConfig configFromCommandLine(const host::CommandLine &cl)
{
    const std::string preset = cl.get("config");
    TrackerConfig config;
    if (preset == "paper") config = TrackerConfig::paper();
    else if (preset != "default") throw std::runtime_error("--config must be 'default' or 'paper', got '" + preset + "'");
    if (cl.flagSet("no-texture")) config.useTexture = false;
    if (cl.flagSet("no-exposure-compensation")) config.useExposureCompensation = false;
    if (cl.flagSet("no-silhouette")) config.useSilhouette = false;
    if (cl.flagSet("no-motion-prior")) config.useMotionPrior = false;
    if (cl.flagSet("no-joint-limits")) config.useJointLimits = false;
    if (cl.flagSet("no-temporal")) config.useTemporal = false;
    if (cl.flagSet("no-recover-on-loss")) config.recoverOnLoss = false;
    if (cl.flagSet("no-occlusion")) config.detectOcclusion = false;
    // --set name=value for the numeric fields of TrackerConfig.
    for (const std::string &assignment : cl.getAll("set")) {
        const auto [name, value] = host::nameNumber("--set", assignment);
        check(applyTrackerSetting(config, name.c_str(), value), "--set");
    }
    if (cl.has("features")) config.maxFeatures = cl.getInt("features");
    if (cl.has("levels")) config.levels = cl.getInt("levels");
    return config;
}

// One log line, through the core's JSON writer. "observed" and "completed"
// list the joints solved from the image and the ones filled in by the
// completion (docs/tracker.md, "The log"); the overlay colours by them.
std::string jsonLine(const Skeleton &skeleton, const ParameterLayout &layout, const BodyShape &shape,
                     const PostureFrame &p, bool completing, double ms)
{
    const TrackResult &r = p.tracking;
    char buf[8192];
    JsonWriter json(buf, sizeof(buf));
    json.beginObject(true);
    json.key("frame"), json.integer(r.frame);
    json.key("features"), json.integer(r.features);
    json.key("contour_points"), json.integer(r.contourPoints);
    // Brightness points per capsule, named by its joint: a limb the tracker
    // does not follow usually has few or none.
    int perJoint[kMaxJoints] = {};
    bool hasCapsule[kMaxJoints] = {};
    for (int c = 0; c < shape.count; ++c) {
        const int joint = shape.capsules[c].joint;
        if (joint < 0) continue;  // a capsule on no joint has no points
        perJoint[joint] += r.featuresPerCapsule[c];
        hasCapsule[joint] = true;
    }
    json.key("segment_features");
    json.beginObject(true);
    for (int j = 0; j < skeleton.jointCount(); ++j)
        if (hasCapsule[j]) json.key(skeleton.joint(j).name), json.integer(perJoint[j]);
    json.endObject();
    json.key("iterations"), json.integer(r.iterations);
    json.key("silhouette_iou"), json.number(r.silhouetteOverlap);
    json.key("residual_grey"), json.number(r.residualGrey);
    json.key("exposure"), json.number(r.exposure);
    json.key("lost"), json.boolean(r.lost);
    json.key("recovered"), json.boolean(r.recovered);
    json.key("reacquire_tried"), json.boolean(r.reacquireTried);
    json.key("reacquired"), json.boolean(r.reacquired);
    json.key("observed");
    json.beginArray(true);
    for (int j = 0; j < skeleton.jointCount(); ++j)
        if (layout.isFree(j) && !p.completed[j]) json.string(skeleton.joint(j).name);
    json.endArray();
    json.key(completing ? "completed" : "frozen");
    json.beginArray(true);
    for (int j = 0; j < skeleton.jointCount(); ++j)
        if (p.completed[j]) json.string(skeleton.joint(j).name);
    json.endArray();
    if (completing) json.key("completion_variance_deg2"), json.number(p.completion.variance * (180 / M_PI) * (180 / M_PI));
    json.key("ms"), json.number(ms);
    json.endObject();
    check(json.status("log line"));
    return std::string(json.text(), json.length());
}

int run(const host::CommandLine &cl)
{
    std::string video = cl.get("video"), cameraPath = cl.get("camera"), skeletonPath = cl.get("skeleton"),
                shapePath = cl.get("shape");
    if (cl.has("sequence")) {
        const std::string dir = cl.get("sequence");
        if (video.empty()) video = dir + "/video.y4m";
        if (cameraPath.empty()) cameraPath = dir + "/camera.json";
        if (skeletonPath.empty()) skeletonPath = dir + "/truth.bvh";
        if (shapePath.empty() && std::filesystem::exists(dir + "/shape.json")) shapePath = dir + "/shape.json";
    }
    if (video.empty() || cameraPath.empty() || skeletonPath.empty())
        throw std::runtime_error("give --sequence DIR, or --video, --camera and --skeleton");
    if (!cl.has("out")) throw std::runtime_error("--out tracked.bvh is required");

    const host::Motion skeletonMotion = host::loadMotion(skeletonPath);
    const Skeleton &skeleton = skeletonMotion.skeleton;
    const int initFrame = cl.getInt("init-frame");
    if (initFrame < 0 || initFrame >= skeletonMotion.frameCount())
        throw std::runtime_error(skeletonPath + ": --init-frame " + std::to_string(initFrame) + " but the MOTION has " +
                                 std::to_string(skeletonMotion.frameCount()) + " frames");
    Expected<Camera> camera = loadCamera(cameraPath.c_str());
    check(camera.status());
    BodyShape shape;
    if (!shapePath.empty()) {
        Expected<BodyShape> loaded = loadShape(shapePath.c_str(), skeleton);
        check(loaded.status());
        shape = *loaded;
    } else {
        shape = defaultShape(skeleton);
    }

    bool fixed[kMaxJoints];
    defaultFixedJoints(skeleton, fixed);
    if (cl.has("fixed")) check(markFixedJoints(skeleton, cl.get("fixed").c_str(), fixed), "--fixed");
    Expected<ParameterLayout> layout = ParameterLayout::create(skeleton, fixed);
    check(layout.status(), skeletonPath);

    JointLimits limits;
    const bool haveLimits = cl.has("limits-from");
    if (haveLimits) limits = host::learnJointLimits(skeleton, cl.getAll("limits-from"), cl.getDouble("limit-margin-deg") * M_PI / 180);

    auto session = std::make_unique<TrackingSession>();
    check(session->video.open(video.c_str()));
    if (session->video.width() != camera->width || session->video.height() != camera->height)
        throw std::runtime_error(video + ": frames of " + std::to_string(session->video.width()) + "x" +
                                 std::to_string(session->video.height()) + " but " + cameraPath + " says " +
                                 std::to_string(camera->width) + "x" + std::to_string(camera->height));
    const TrackerConfig config = configFromCommandLine(cl);
    check(session->tracker.configure(skeleton, shape, *layout, *camera, config, haveLimits ? &limits : nullptr));
    const double fps = session->video.frameRate();
    // The basis completes the hidden joints and, unless the paper's method
    // is asked for, holds the posture as a prior; without --basis, the
    // built-in one when it fits the skeleton.
    const bool paper = cl.get("config") == "paper";
    const double priorWeight = cl.has("prior-weight") ? cl.getDouble("prior-weight") : paper ? 0.0 : kDefaultPriorWeight;
    const double priorRadius = cl.has("prior-radius") ? cl.getDouble("prior-radius") : kDefaultPriorRadius;
    const bool wantCompletion = !cl.flagSet("no-completion");
    bool haveBasis = false;
    // A --basis given is read even when nothing uses it: a wrong path is an
    // error, not ignored.
    if (wantCompletion || priorWeight > 0 || cl.has("basis")) {
        const char *note = nullptr;
        check(chooseBasis(cl.has("basis") ? cl.get("basis").c_str() : nullptr, skeleton, session->basis, haveBasis,
                          &note));
        if (note)
            std::fprintf(stderr, "track: %s: hidden joints keep their last value, no posture prior (give --basis)\n",
                         note);
    }
    const bool completing = wantCompletion && haveBasis;
    CompletionOptions completion;
    completion.learnDynamics = kTrackingLearnsDynamics;
    completion.method = defaultCompletionMethod(paper, completing ? &session->basis : nullptr, fps);
    if (cl.has("completion")) {
        Expected<CompletionMethod> method = parseCompletionMethod(cl.get("completion").c_str());
        check(method.status(), "--completion");
        completion.method = *method;
    } else if (completion.method == CompletionMethod::Regularised) {
        std::fprintf(stderr, "track: the basis models %g frames/s and the video is %g: completing per frame "
                             "(regularised) instead of temporal\n", session->basis.frameRate(), fps);
    }
    completion.adaptive = cl.flagSet("adaptive");
    if (cl.has("shrinkage")) completion.shrinkage = cl.getDouble("shrinkage");
    for (const std::string &assignment : cl.getAll("completion-set")) {
        const auto [key, value] = host::nameNumber("--completion-set", assignment);
        check(applyCompletionSetting(completion, key.c_str(), value), "--completion-set");
    }
    check(session->posture.configure(session->tracker, skeleton, haveBasis ? &session->basis : nullptr, completion,
                                     1.0 / fps, priorWeight, priorRadius, completing),
          haveBasis ? cl.get("basis") : "");

    const std::string outPath = cl.get("out");
    BvhWriter writer;
    check(writer.open(outPath.c_str(), skeleton, 1.0 / fps));
    std::FILE *log = nullptr;
    if (cl.has("log")) {
        log = std::fopen(cl.get("log").c_str(), "w");
        if (!log) throw std::runtime_error(cl.get("log") + ": cannot open for writing");
    }

    Pose pose;
    const std::vector<double> &init = skeletonMotion.frames[initFrame];
    poseFromChannels(skeleton, init.data(), pose);
    std::vector<double> channels(init), reference(init);

    // --one-step: every frame is tracked from the truth of the two frames
    // before it, so the output is the error one frame adds to a perfect
    // past (docs/tracker.md, "The one-step error").
    // --one-step-offset puts a known error into both poses
    // (host::applyPoseOffset): the output then shows how far one solve
    // pulls an error back (docs/tracker.md, "The contraction").
    const bool oneStep = cl.flagSet("one-step") || cl.has("one-step-offset");
    host::PoseOffset offset;
    if (cl.has("one-step-offset")) {
        const std::string spec = cl.get("one-step-offset");
        const std::vector<double> values = host::numberList("one-step-offset", spec);
        const double deg = values.empty() ? -1 : values[0], mm = values.size() > 1 ? values[1] : 0;
        // An empty item (",5", "10,") is refused, not skipped: which number is which counts.
        const auto items = static_cast<std::size_t>(std::count(spec.begin(), spec.end(), ',')) + 1;
        if (values.size() != items || items > 2 || deg > 180 || mm > 1e4)
            throw std::runtime_error("--one-step-offset: '" + spec +
                                     "' is not DEG[,MM] with 0 <= DEG <= 180 and 0 <= MM <= 10000");
        offset.rotationRad = deg * M_PI / 180;
        offset.rootTranslation = mm / shape.mmPerUnit;
    }
    const auto truthPose = [&](int f) {
        Pose p;
        poseFromChannels(skeleton, skeletonMotion.frames[initFrame + f].data(), p);
        return p;
    };

    const int total = session->video.frameCount();
    const int maxFrames = cl.has("max-frames") ? cl.getInt("max-frames") : (1 << 30);
    std::vector<double> times;
    const bool quiet = cl.flagSet("quiet");
    int lostFrames = 0, reacquiredFrames = 0;
    for (int f = 0; f < maxFrames; ++f) {
        Status st = session->video.readFrame(session->frame);
        if (isEndOfStream(st)) break;
        check(st);
        PostureFrame result;
        if (oneStep && f > 0) {
            if (initFrame + f >= skeletonMotion.frameCount())
                throw std::runtime_error(skeletonPath + ": --one-step needs the true pose of frame " + std::to_string(f) +
                                         " but the MOTION ends at frame " +
                                         std::to_string(skeletonMotion.frameCount() - 1 - initFrame));
            Pose current = truthPose(f - 1), previous = truthPose(f >= 2 ? f - 2 : f - 1);
            if (offset.rotationRad > 0 || offset.rootTranslation > 0) {
                offset.seed = static_cast<std::uint32_t>(f);
                host::applyPoseOffset(skeleton, *layout, offset, current, previous);
            }
            check(session->tracker.reseed(current, previous), video + ": frame " + std::to_string(f));
        }
        const auto t0 = std::chrono::steady_clock::now();
        if (f == 0) check(session->posture.initialize(session->frame.view(), pose), video + ": frame 0");
        else check(session->posture.track(session->frame.view(), result), video + ": frame " + std::to_string(f));
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (f > 0) times.push_back(ms);
        lostFrames += result.tracking.lost;
        reacquiredFrames += result.tracking.reacquired;
        channelsFromPose(skeleton, session->tracker.pose(), reference.data(), channels.data());
        reference = channels;
        check(writer.writeFrame(channels.data()));
        if (log) {
            result.tracking.frame = f;
            std::fprintf(log, "%s\n", jsonLine(skeleton, *layout, shape, result, completing, ms).c_str());
        }
        if (!quiet && (f % 30 == 0 || f + 1 == total))
            std::fprintf(stderr, "\rtrack: frame %d/%d", f + 1, total), std::fflush(stderr);
    }
    if (!quiet) std::fprintf(stderr, "\n");
    check(writer.close());
    if (log) std::fclose(log);
    if (!times.empty()) {
        std::sort(times.begin(), times.end());
        std::printf("tracked %zu frames: median %.2f ms, p95 %.2f ms per frame; %d loss events; %d re-acquired; "
                    "tracker state %.2f MiB\n",
                    times.size() + 1, times[times.size() / 2], times[times.size() * 95 / 100], lostFrames,
                    reacquiredFrames, GradientTracker::memoryBytes() / 1048576.0);
    }
    return 0;
}

}  // namespace

int track(int argc, char **argv)
{
    host::CommandLine cl("track", "Tracks the 3D pose of a person in recorded frames (docs/tracker.md).");
    cl.option("sequence", "ground-truth sequence folder (video.y4m, camera.json, shape.json, truth.bvh)")
        .option("video", "recorded frames (Y4M)")
        .option("camera", "camera.json")
        .option("skeleton", "BVH whose hierarchy is tracked; its MOTION gives the initial pose")
        .option("shape", "shape.json (default: capsules from the bone lengths)")
        .option("init-frame", "initial pose = this frame of the skeleton's MOTION", "0")
        .option("basis", "posture eigenbasis (.etb) that completes the joints the image does not show "
                         "(default: the built-in basis that fits the skeleton, CMU 131 or Bandai dataset 1)")
        .option("completion", "mean | paper | least-squares | regularised | temporal (default: temporal; paper with --config paper)")
        .flag("adaptive", "adapt the completion's statistics to the tracked person")
        .option("completion-set", "KEY=NUMBER: one completion option by its key in docs/completion.md (r, obs-var, "
                                  "learn-dynamics, ...; repeatable)")
        .option("prior-weight", "weight of the eigenbasis prior in the tracker's normal equations (0: none; default 10, "
                                "0 with --config paper)")
        .option("prior-radius", "Mahalanobis distance, in units of sqrt(parameters), within which the prior does not pull "
                                "(default 3; 0: it pulls everywhere)")
        .option("shrinkage", "shrink the basis covariance towards its diagonal by this share (0..1)")
        .flag("no-completion", "hidden joints keep their last observed value (the basis still gives the prior)")
        .option("out", "tracked motion (BVH)")
        .option("log", "per-frame JSON-lines log")
        .option("config", "tracker configuration: default | paper", "default")
        .option("limits-from", "BVH file or folder of training motion for joint limits (repeatable)")
        .option("limit-margin-deg", "margin around the training range of each joint", "10")
        .option("fixed", "comma-separated joints to keep at their initial rotation")
        .option("features", "feature points per frame")
        .option("set", "NAME=VALUE: a numeric tracker setting (docs/tracker.md; repeatable)")
        .flag("one-step", "diagnostic: track every frame from the skeleton MOTION's true poses of the two frames "
                          "before it (the output scores the error one frame adds; docs/tracker.md)")
        .option("one-step-offset", "DEG[,MM]: --one-step with both true poses moved by DEG about a random axis at "
                                   "every free joint and MM at the root (how far one solve pulls an error back)")
        .option("levels", "pyramid levels (default: from the image width, 2 at 320x240, 3 at 640x480)")
        .option("max-frames", "stop after this many frames")
        .flag("no-texture", "disable the texture-memory (drift) term")
        .flag("no-exposure-compensation", "track the frames at the exposure they come with")
        .flag("no-silhouette", "disable the silhouette term")
        .flag("no-motion-prior", "disable the damped-velocity prior")
        .flag("no-joint-limits", "disable the joint limits")
        .flag("no-temporal", "disable the frame-to-frame brightness term")
        .flag("no-recover-on-loss", "do not try re-acquisition at once when tracking is lost")
        .flag("no-occlusion", "solve every segment, never judge one hidden (no completion)")
        .flag("quiet", "no progress output");
    if (!cl.parse(argc, argv)) return cl.helpShown() ? 0 : 2;
    try {
        return run(cl);
    } catch (const std::exception &e) {
        return host::fail("track", e.what());
    }
}

}  // namespace eigentrack::cli
