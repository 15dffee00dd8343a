#include "eigentrack/firmware/daemon.hpp"

#include <time.h>

#include <cmath>
#include <cstdarg>
#include <cstring>

#include "eigentrack/basis_file.hpp"
#include "eigentrack/builtin_basis.hpp"
#include "eigentrack/json.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/tracking_setup.hpp"

namespace eigentrack::firmware {

namespace {

bool isFinite(const Pose &pose, int joints)
{
    for (int j = 0; j < joints; ++j)
        if (!pose.translation[j].allFinite() || !pose.rotation[j].coeffs().allFinite()) return false;
    return true;
}

}  // namespace

const char *faultName(Fault fault)
{
    switch (fault) {
    case Fault::SourceLost: return "source_lost";
    case Fault::CorruptFrame: return "corrupt_frame";
    case Fault::WrongSize: return "wrong_size";
    case Fault::FramesDropped: return "frames_dropped";
    case Fault::Renumbered: return "renumbered";
    case Fault::Duplicate: return "duplicate_frame";
    case Fault::OutOfOrder: return "out_of_order";
    case Fault::LateFrame: return "late_frame";
    case Fault::Diverged: return "diverged";
    case Fault::TrackingLost: return "tracking_lost";
    case Fault::Count: break;
    }
    return "?";
}

void Daemon::sleepMs(int ms)
{
    timespec t{ms / 1000, (ms % 1000) * 1000000L};
    while (nanosleep(&t, &t) == -1 && errno == EINTR) {
    }
}

Status Daemon::setUp(const DaemonConfig &config)
{
    config_ = config;
    ET_TRY(checkConfig(config_));
    ET_TRY(loadModel());
    Expected<hal::SourceSpec> spec = hal::parseSourceSpec(config_.source);
    ET_TRY(spec.status());
    hal::Y4mSourceOptions fileOptions;
    fileOptions.paced = config_.capture.paced;
    fileOptions.loop = config_.capture.loop;
    ET_TRY(source_.create(*spec, fileOptions, deviceOps_));
    Status opened = openSource();
    // A camera may come later (plugged in after boot); a file must be there.
    if (!opened && spec->kind == hal::SourceKind::File) return opened;
    const double fps = opened && source_->frameRate() > 0 ? source_->frameRate() : config_.capture.fps;
    chooseCompletion(fps);
    // The paper's method has no posture prior.
    const double priorWeight = paperPreset() ? 0.0 : config_.model.priorWeight;
    ET_TRY(posture_.configure(tracker_, skeleton_, haveBasis_ ? &basis_ : nullptr, completion_, 1.0 / fps, priorWeight,
                              config_.model.priorRadius));
    ET_TRY(openOutputs(fps));

    startNs_ = hal::monotonicNowNs();
    windowStartNs_ = startNs_;
    {
        JsonWriter json(line_, sizeof(line_));
        json.beginObject(true);
        json.key("event"), json.string("start");
        json.key("source"), json.string(opened ? source_->name() : config_.source);
        json.key("width"), json.integer(camera_.width);
        json.key("height"), json.integer(camera_.height);
        json.key("fps"), json.number(fps);
        json.key("joints"), json.integer(skeleton_.jointCount());
        json.key("pose_parameters"), json.integer(layout_.count());
        json.key("completion"), haveBasis_ ? json.string(completionMethodName(completion_.method)) : json.null();
        if (basisNote_) json.key("note"), json.string(basisNote_);
        json.key("vmc_bones"), json.integer(vmc_.isOpen() ? vmc_.mappedBones() : 0);
        json.endObject();
        ET_TRY(json.status("start event"));
        ET_TRY(writeLine(json.text(), json.length()));
    }
    running_ = true;
    if (!opened) sourceFailed(opened);
    return Status::ok();
}

Status Daemon::loadModel()
{
    static BvhReader reader;  // 40 KiB: not on the stack
    ET_TRY(reader.open(config_.model.skeleton));
    skeleton_ = reader.skeleton();
    if (config_.model.initFrame >= reader.frameCount())
        return Status::error(EINVAL, "%s: model.init_frame %d but the MOTION has %d frames", config_.model.skeleton,
                             config_.model.initFrame, reader.frameCount());
    for (int f = 0; f <= config_.model.initFrame; ++f) ET_TRY(reader.readFrame(reference_));
    reader.close();
    initialPose_ = Pose::rest(skeleton_);
    poseFromChannels(skeleton_, reference_, initialPose_);
    lastGoodPose_ = initialPose_;
    std::memcpy(channels_, reference_, sizeof(channels_));

    Expected<Camera> camera = loadCamera(config_.model.camera);
    ET_TRY(camera.status());
    camera_ = *camera;
    if (config_.model.shape[0]) {
        Expected<BodyShape> shape = loadShape(config_.model.shape, skeleton_);
        ET_TRY(shape.status());
        shape_ = *shape;
    } else {
        ET_TRY(defaultShape(skeleton_, shape_));
    }
    metresPerUnit_ = shape_.mmPerUnit / 1000.0;

    bool fixed[kMaxJoints];
    defaultFixedJoints(skeleton_, fixed);
    if (config_.tracker.fixed[0]) ET_TRY(markFixedJoints(skeleton_, config_.tracker.fixed, fixed));
    Expected<ParameterLayout> layout = ParameterLayout::create(skeleton_, fixed);
    ET_TRY(layout.status());
    layout_ = *layout;

    if (paperPreset()) trackerConfig_ = TrackerConfig::paper();
    else if (std::strcmp(config_.tracker.preset, "default") == 0) trackerConfig_ = TrackerConfig();
    else return Status::error(EINVAL, "tracker.preset must be 'default' or 'paper', not '%s'", config_.tracker.preset);
    if (config_.tracker.features > 0) trackerConfig_.maxFeatures = config_.tracker.features;
    if (config_.tracker.levels > 0) trackerConfig_.levels = config_.tracker.levels;
    trackerConfig_.recoverOnLoss = config_.tracker.recoverOnLoss;
    trackerConfig_.bandPass = static_cast<float>(config_.tracker.bandPass);
    if (config_.tracker.balanceWeight >= 0) trackerConfig_.balanceWeight = static_cast<float>(config_.tracker.balanceWeight);
    if (config_.tracker.reacquireInterval >= 0) trackerConfig_.reacquireInterval = config_.tracker.reacquireInterval;
    if (config_.tracker.reacquirePeriod >= 0) trackerConfig_.reacquirePeriod = config_.tracker.reacquirePeriod;
    ET_TRY(tracker_.configure(skeleton_, shape_, layout_, camera_, trackerConfig_, nullptr));

    // The basis: a file, or the built-in one when it fits the skeleton.
    haveBasis_ = false;
    if (config_.model.basis[0]) ET_TRY(chooseBasis(config_.model.basis, skeleton_, basis_, haveBasis_, &basisNote_));
    else basisNote_ = "no basis configured";
    if (config_.model.completion[0]) {
        Expected<CompletionMethod> method = parseCompletionMethod(config_.model.completion);
        ET_TRY(method.status());
        completion_.method = *method;
    }
    completion_.learnDynamics = kTrackingLearnsDynamics;
    completion_.adaptive = config_.model.adaptive;
    completion_.shrinkage = config_.model.shrinkage;
    return Status::ok();
}

// As `eigentrack track` chooses: temporal by default (paper with the
// paper's tracker), and per-frame (regularised) when the basis' rate is
// not a whole multiple of the video's, which the temporal model needs.
void Daemon::chooseCompletion(double fps)
{
    if (config_.model.completion[0]) return;
    completion_.method = defaultCompletionMethod(paperPreset(), haveBasis_ ? &basis_ : nullptr, fps);
}

Status Daemon::openOutputs(double fps)
{
    if (std::strcmp(config_.output.json, "-") == 0) {
        json_ = stdout;
        jsonIsStdout_ = true;
    } else if (config_.output.json[0]) {
        json_ = std::fopen(config_.output.json, "w");
        if (!json_) return Status::error(errno, "output.json: %s: %s", config_.output.json, std::strerror(errno));
    }
    if (config_.output.bvh[0]) {
        ET_TRY(bvh_.open(config_.output.bvh, skeleton_, 1.0 / fps));
        // On disk at once: a crash before the first flush leaves a valid
        // BVH of 0 frames, not an empty file.
        ET_TRY(bvh_.flush());
    }
    if (config_.output.vmcPort > 0)
        ET_TRY(vmc_.open(config_.output.vmcHost, config_.output.vmcPort, skeleton_, metresPerUnit_));
    return Status::ok();
}

Status Daemon::openSource()
{
    hal::SourceSettings settings;
    settings.width = config_.capture.width;
    settings.height = config_.capture.height;
    settings.fps = config_.capture.fps;
    Status status = source_->open(settings);
    if (status && (source_->width() != camera_.width || source_->height() != camera_.height)) {
        status = Status::error(EINVAL, "%s: frames of %d x %d, but %s says %d x %d", source_->name(), source_->width(),
                               source_->height(), config_.model.camera, camera_.width, camera_.height);
        // A camera that came back at another size: the tracker cannot use
        // it, and this is what the user has to know.
        if (running_) raiseFault(Fault::WrongSize, "%s", status.message());
    }
    if (status) status = source_->start();
    if (!status) {
        source_->close();
        return status;
    }
    sourceOpen_ = true;
    needsInitialize_ = true;
    order_.reset();
    uncheckedFrames_ = 0;
    return Status::ok();
}

void Daemon::sourceFailed(const Status &status)
{
    if (sourceOpen_) {
        const hal::SourceStats &s = source_->stats();
        sourceBase_[0] += s.dropped;
        sourceBase_[1] += s.errorFrames;
        sourceBase_[2] += s.timeouts;
        source_->close();
        sourceOpen_ = false;
        ++stats_.sourceFaults;
        vmc_.sendNotTracking();
    }
    reopenDelayMs_ = reopenDelayMs_ == 0 ? config_.faults.reopenMinMs : reopenDelayMs_ * 2;
    if (reopenDelayMs_ > config_.faults.reopenMaxMs) reopenDelayMs_ = config_.faults.reopenMaxMs;
    reopenAtNs_ = hal::monotonicNowNs() + static_cast<std::int64_t>(reopenDelayMs_) * 1000000LL;
    // Once per loss: the tries that fail while it lasts count as occurrences.
    raiseFault(Fault::SourceLost, "%s; reopening in %d ms, backing off to every %d ms", status.message(),
               reopenDelayMs_, config_.faults.reopenMaxMs);
}

Status Daemon::reopenWhenDue()
{
    const std::int64_t now = hal::monotonicNowNs();
    if (now < reopenAtNs_) {
        const std::int64_t waitMs = (reopenAtNs_ - now + 999999) / 1000000;
        sleepMs(static_cast<int>(waitMs < 100 ? waitMs : 100));  // stays responsive to signals
        return Status::ok();
    }
    ++reopenAttempts_;
    const Status status = openSource();
    if (!status) {
        sourceFailed(status);
        return Status::ok();
    }
    ++stats_.reopened;
    clearFault(Fault::SourceLost);
    reopenDelayMs_ = 0;
    reopenAttempts_ = 0;
    return Status::ok();
}

bool Daemon::divergence(const PostureFrame &result, char *reason, int capacity) const
{
    const Pose &pose = posture_.pose();
    if (!isFinite(pose, skeleton_.jointCount())) {
        std::snprintf(reason, static_cast<std::size_t>(capacity), "the pose is not finite");
        return true;
    }
    // NaN compares false: a residual that is not a number is divergence too.
    const double residual = result.tracking.residualGrey;
    if (config_.faults.maxResidualGrey > 0 && !(residual <= config_.faults.maxResidualGrey)) {
        std::snprintf(reason, static_cast<std::size_t>(capacity),
                      "the brightness residual exploded: %.1f grey levels, faults.max_residual_grey is %g", residual,
                      config_.faults.maxResidualGrey);
        return true;
    }
    // A frame of noise or of one grey level leaves the residual modest (the
    // solver fits what it can) but the silhouette gone: measured on CMU
    // 131_01 at 160 x 120, IoU 0.59 → 0.00 for noise, 0.36 → 0.00 for grey,
    // residual 22.9 and 11.1. A person does not vanish in one frame.
    const double overlap = result.tracking.silhouetteOverlap;
    const double lostOverlap = trackerConfig_.lostOverlap;
    if (lastGoodOverlap_ >= kCollapseFrom * lostOverlap && !(overlap >= lostOverlap)) {
        std::snprintf(reason, static_cast<std::size_t>(capacity),
                      "the silhouette vanished: IoU %.2f after %.2f, the tracker's loss bound is %.2f", overlap,
                      lastGoodOverlap_, lostOverlap);
        return true;
    }
    const int root = layout_.rootJoint();
    const double stepM = (pose.translation[root] - lastGoodPose_.translation[root]).norm() * metresPerUnit_;
    // A re-acquisition moves the body onto the person it had lost, metres at
    // times, and has checked the move against the image: that jump is the
    // repair, not the fault.
    if (config_.faults.maxRootStepM > 0 && stepM > config_.faults.maxRootStepM && !result.tracking.reacquired) {
        std::snprintf(reason, static_cast<std::size_t>(capacity),
                      "the root jumped %.2f m in one frame, faults.max_root_step_m is %g", stepM,
                      config_.faults.maxRootStepM);
        return true;
    }
    return false;
}

// Size, order and age, before the tracker sees the frame: false discards it.
bool Daemon::acceptFrame(const hal::Frame &frame)
{
    if (frame.width != camera_.width || frame.height != camera_.height) {
        ++stats_.wrongSize;
        ++uncheckedFrames_;
        raiseFault(Fault::WrongSize, "%s: frame %u is %d x %d, but %s says %d x %d: discarded", source_->name(),
                   frame.sequence, frame.width, frame.height, config_.model.camera, camera_.width, camera_.height);
        return false;
    }
    const hal::FrameOrderResult order = order_.check(frame.sequence, frame.timestampNs, uncheckedFrames_);
    if (order.accepted()) uncheckedFrames_ = 0;
    const double sinceMs = (frame.timestampNs - order.lastTimestampNs) * 1e-6;
    switch (order.order) {
    case hal::FrameOrder::First:
    case hal::FrameOrder::Next: break;
    case hal::FrameOrder::Gap:
        ++stats_.gaps;
        raiseFault(Fault::FramesDropped, "%s: frame %u follows frame %u: %u frames missing", source_->name(),
                   frame.sequence, order.lastSequence, order.missing);
        break;
    case hal::FrameOrder::Renumbered:
        raiseFault(Fault::Renumbered, "%s: frame %u follows frame %u, %.1f ms later: the count went back, frames are "
                   "taken in the order of their timestamps", source_->name(), frame.sequence, order.lastSequence,
                   sinceMs);
        break;
    case hal::FrameOrder::Duplicate:
        ++stats_.duplicates;
        raiseFault(Fault::Duplicate, "%s: frame %u (timestamp %lld ns) was delivered again: discarded",
                   source_->name(), frame.sequence, static_cast<long long>(frame.timestampNs));
        return false;
    case hal::FrameOrder::Backwards:
        ++stats_.outOfOrder;
        raiseFault(Fault::OutOfOrder, "%s: frame %u was captured %.1f ms before frame %u, which came first: "
                   "discarded", source_->name(), frame.sequence, -sinceMs, order.lastSequence);
        return false;
    case hal::FrameOrder::Restart:
        // The clock itself went back: a new time line, tracked from the
        // last good pose as after a reopening.
        ++stats_.outOfOrder;
        needsInitialize_ = true;
        raiseFault(Fault::OutOfOrder, "%s: frame %u: the timestamps went back %.1f ms and stayed there: tracking "
                   "starts again from the last good pose", source_->name(), frame.sequence, -sinceMs);
        break;
    }
    // Late frames are in order, so they are tracked; the output says how
    // old they are in latency_ms.
    const double ageMs = (hal::monotonicNowNs() - frame.timestampNs) * 1e-6;
    if (ageMs > kLateFrameMs) {
        ++stats_.lateFrames;
        raiseFault(Fault::LateFrame, "%s: frame %u arrived %.0f ms after its capture (more than %d ms)",
                   source_->name(), frame.sequence, ageMs, kLateFrameMs);
    }
    return true;
}

// The source skipped a damaged frame; its number is used up.
void Daemon::corruptFrame(const Status &status)
{
    ++uncheckedFrames_;
    raiseFault(Fault::CorruptFrame, "%s", status.message());
}

void Daemon::raiseFault(Fault fault, const char *format, ...)
{
    FaultState &state = faults_[static_cast<int>(fault)];
    state.raised = true;
    state.cleanFrames = 0;
    ++state.occurrences;
    if (state.active) return;
    state.active = true;
    state.occurrences = 1;
    char message[kMaxStatusMessage + 256];
    va_list args;
    va_start(args, format);
    std::vsnprintf(message, sizeof(message), format, args);
    va_end(args);
    std::fprintf(stderr, "eigentrackd: fault %s at frame %lld: %s\n", faultName(fault), stats_.frames, message);
    JsonWriter json(line_, sizeof(line_));
    json.beginObject(true);
    json.key("event"), json.string("fault");
    json.key("fault"), json.string(faultName(fault));
    json.key("frame"), json.integer(stats_.frames);
    json.key("message"), json.string(message);
    json.endObject();
    if (json.isOk()) (void)writeLine(json.text(), json.length());
}

void Daemon::clearFault(Fault fault)
{
    FaultState &state = faults_[static_cast<int>(fault)];
    if (!state.active) return;
    state.active = false;
    // The frame that ended it: the reopened source's first, or the last
    // of kFaultClearFrames without it.
    const long long frame = fault == Fault::SourceLost ? stats_.frames : stats_.frames - 1;
    std::fprintf(stderr, "eigentrackd: fault %s cleared at frame %lld after %lld occurrences\n", faultName(fault),
                 frame, state.occurrences);
    JsonWriter json(line_, sizeof(line_));
    json.beginObject(true);
    json.key("event"), json.string("fault_cleared");
    json.key("fault"), json.string(faultName(fault));
    json.key("frame"), json.integer(frame);
    json.key("occurrences"), json.integer(state.occurrences);
    json.endObject();
    if (json.isOk()) (void)writeLine(json.text(), json.length());
    state.occurrences = 0;
}

// At the end of each turn of the loop: a fault that has not occurred for
// kFaultClearFrames frames output in a row is over. A lost source clears
// when it has been reopened, not here.
void Daemon::endTurn(bool emitted)
{
    for (int f = 0; f < static_cast<int>(Fault::Count); ++f) {
        FaultState &state = faults_[f];
        const bool raised = state.raised;
        state.raised = false;
        if (!emitted || !state.active || raised || f == static_cast<int>(Fault::SourceLost)) continue;
        if (++state.cleanFrames >= kFaultClearFrames) clearFault(static_cast<Fault>(f));
    }
}

Status Daemon::trackFrame(const hal::Frame &frame)
{
    const ImageView<const std::uint8_t> view = frame.view();
    if (needsInitialize_) {
        result_ = PostureFrame();
        ET_TRY(posture_.initialize(view, lastGoodPose_));
        needsInitialize_ = false;
        lastGoodOverlap_ = 0;  // no silhouette measured yet
        return Status::ok();
    }
    ET_TRY(posture_.track(view, result_));
    if (result_.tracking.lost) raiseFault(Fault::TrackingLost, "the tracker lost the person (silhouette IoU %.2f)",
                                          result_.tracking.silhouetteOverlap);
    char reason[160];
    if (!divergence(result_, reason, sizeof(reason))) {
        lastGoodPose_ = posture_.pose();
        lastGoodOverlap_ = result_.tracking.silhouetteOverlap;
        return Status::ok();
    }
    // The output holds the last good pose. The frame that made the solver
    // diverge (noise, a blank frame) must not stay the reference the next
    // frame is compared with, nor teach the background: start again from
    // the last good pose on this frame now, and on the next frame, too.
    ++stats_.divergences;
    raiseFault(Fault::Diverged, "%s: tracking starts again from the last good pose", reason);
    ET_TRY(posture_.initialize(view, lastGoodPose_));
    needsInitialize_ = true;
    return Status::ok();
}

Status Daemon::step()
{
    emitted_ = false;
    const Status status = takeFrame();
    endTurn(emitted_);
    return status;
}

Status Daemon::takeFrame()
{
    if (!sourceOpen_) return reopenWhenDue();
    long long skipped = 0;
    Status corrupt;
    Expected<hal::Frame> frame = hal::waitNewestFrame(*source_, config_.capture.frameTimeoutMs, skipped, &corrupt);
    stats_.skipped += skipped;
    uncheckedFrames_ += skipped;
    if (!corrupt) corruptFrame(corrupt);
    if (!frame) {
        const Status &status = frame.status();
        if (hal::isTimeout(status)) return Status::ok();
        if (hal::isCorruptFrame(status)) {
            corruptFrame(status);
            return Status::ok();
        }
        if (isEndOfStream(status) || source_.spec().kind == hal::SourceKind::File) return status;
        sourceFailed(status);
        return Status::ok();
    }
    const bool accepted = acceptFrame(*frame);
    const Status tracked = accepted ? trackFrame(*frame) : Status::ok();
    const Status released = source_->release(*frame);
    ET_TRY(tracked);
    if (!released) {
        sourceFailed(released);
        return Status::ok();
    }
    if (!accepted) return Status::ok();
    ET_TRY(emitFrame(*frame, skipped));
    emitted_ = true;
    if (config_.output.statsSeconds > 0 &&
        hal::monotonicNowNs() - windowStartNs_ >= static_cast<std::int64_t>(config_.output.statsSeconds * 1e9))
        writeStats(false);
    if (config_.maxFrames > 0 && stats_.frames >= config_.maxFrames)
        return Status::error(ENODATA, "run.max_frames = %lld frames done", config_.maxFrames);
    return Status::ok();
}

Status Daemon::emitFrame(const hal::Frame &frame, long long skipped)
{
    const Pose &pose = posture_.pose();
    forwardKinematics(skeleton_, pose, world_);
    channelsFromPose(skeleton_, pose, reference_, channels_);
    std::memcpy(reference_, channels_, sizeof(double) * static_cast<std::size_t>(skeleton_.channelCount()));
    stats_.lostFrames += result_.tracking.lost;

    if (bvh_.isOpen()) {
        ET_TRY(bvh_.writeFrame(channels_));
        if (bvh_.framesWritten() % config_.output.bvhFlushFrames == 0) ET_TRY(bvh_.flush());
    }
    const std::int64_t now = hal::monotonicNowNs();
    if (vmc_.isOpen()) ET_TRY(vmc_.send(world_, (now - startNs_) * 1e-9));

    const double latencyMs = (now - frame.timestampNs) * 1e-6;
    windowLatencySumMs_ += latencyMs;
    if (latencyMs > windowLatencyMaxMs_) windowLatencyMaxMs_ = latencyMs;
    ++windowFrames_;
    if (json_) {
        const TrackResult &t = result_.tracking;
        JsonWriter json(line_, sizeof(line_));
        json.beginObject(true);
        json.key("frame"), json.integer(stats_.frames);
        json.key("sequence"), json.integer(frame.sequence);
        json.key("timestamp_ns"), json.integer(frame.timestampNs);
        json.key("latency_ms"), json.number(std::round(latencyMs * 1000) / 1000);
        json.key("skipped"), json.integer(skipped);
        json.key("features"), json.integer(t.features);
        json.key("silhouette_iou"), json.number(t.silhouetteOverlap);
        json.key("residual_grey"), json.number(t.residualGrey);
        json.key("exposure"), json.number(t.exposure);
        json.key("lost"), json.boolean(t.lost);
        json.key("reacquired"), json.boolean(t.reacquired);
        json.key("completed_joints"), json.integer(result_.completedJoints);
        if (config_.output.jsonPose) {
            json.key("channels");
            json.numbers(channels_, skeleton_.channelCount());
        }
        json.endObject();
        ET_TRY(json.status("frame line"));
        ET_TRY(writeLine(json.text(), json.length()));
    }
    ++stats_.frames;
    return Status::ok();
}

Status Daemon::writeLine(const char *text, std::size_t length)
{
    if (!json_) return Status::ok();
    if (std::fwrite(text, 1, length, json_) != length || std::fputc('\n', json_) == EOF || std::fflush(json_) != 0) {
        // A closed pipe or a full disk must not stop the tracker: stop writing.
        if (!jsonIsStdout_) std::fclose(json_);
        json_ = nullptr;
    }
    return Status::ok();
}

void Daemon::writeStats(bool final)
{
    const std::int64_t now = hal::monotonicNowNs();
    const double seconds = (now - windowStartNs_) * 1e-9;
    const double fps = seconds > 0 ? windowFrames_ / seconds : 0.0;
    const double latency = windowFrames_ > 0 ? windowLatencySumMs_ / windowFrames_ : 0.0;
    const hal::SourceStats *s = sourceOpen_ ? &source_->stats() : nullptr;
    stats_.dropped = sourceBase_[0] + (s ? s->dropped : 0);
    stats_.errorFrames = sourceBase_[1] + (s ? s->errorFrames : 0);
    stats_.timeouts = sourceBase_[2] + (s ? s->timeouts : 0);

    JsonWriter json(line_, sizeof(line_));
    json.beginObject(true);
    json.key("event"), json.string(final ? "final_stats" : "stats");
    json.key("fps"), json.number(std::round(fps * 100) / 100);
    json.key("latency_ms_mean"), json.number(std::round(latency * 100) / 100);
    json.key("latency_ms_max"), json.number(std::round(windowLatencyMaxMs_ * 100) / 100);
    json.key("frames"), json.integer(stats_.frames);
    json.key("skipped"), json.integer(stats_.skipped);
    json.key("dropped"), json.integer(stats_.dropped);
    json.key("error_frames"), json.integer(stats_.errorFrames);
    json.key("timeouts"), json.integer(stats_.timeouts);
    json.key("source_faults"), json.integer(stats_.sourceFaults);
    json.key("divergences"), json.integer(stats_.divergences);
    json.key("lost_frames"), json.integer(stats_.lostFrames);
    json.key("wrong_size"), json.integer(stats_.wrongSize);
    json.key("duplicates"), json.integer(stats_.duplicates);
    json.key("out_of_order"), json.integer(stats_.outOfOrder);
    json.key("gaps"), json.integer(stats_.gaps);
    json.key("late_frames"), json.integer(stats_.lateFrames);
    json.key("residual_grey"), json.number(result_.tracking.residualGrey);
    json.key("silhouette_iou"), json.number(result_.tracking.silhouetteOverlap);
    json.key("vmc_packets"), json.integer(vmc_.stats().packets);
    json.key("vmc_dropped"), json.integer(vmc_.stats().dropped + vmc_.stats().failed);
    json.endObject();
    if (json.isOk()) (void)writeLine(json.text(), json.length());
    // The journal's line (stderr): people read this one.
    std::fprintf(stderr,
                 "eigentrackd: %.1f fps, latency %.1f ms (max %.1f); %lld frames, %lld skipped, %lld dropped, "
                 "%lld corrupt, %lld source faults, %lld divergences, %lld lost; discarded %lld wrong size, "
                 "%lld duplicates, %lld out of order; %lld late; residual %.1f, IoU %.2f\n",
                 fps, latency, windowLatencyMaxMs_, stats_.frames, stats_.skipped, stats_.dropped, stats_.errorFrames,
                 stats_.sourceFaults, stats_.divergences, stats_.lostFrames, stats_.wrongSize, stats_.duplicates,
                 stats_.outOfOrder, stats_.lateFrames, result_.tracking.residualGrey,
                 result_.tracking.silhouetteOverlap);
    windowStartNs_ = now;
    windowFrames_ = 0;
    windowLatencySumMs_ = 0;
    windowLatencyMaxMs_ = 0;
}

Status Daemon::run(const volatile std::sig_atomic_t &stop)
{
    while (!stop) {
        const Status status = step();
        if (status) continue;
        if (isEndOfStream(status)) return shutDown(status.message());
        (void)shutDown(status.message());
        return status;
    }
    return shutDown("stopped by a signal");
}

Status Daemon::shutDown(const char *reason)
{
    if (running_) writeStats(true);
    if (sourceOpen_) {
        (void)source_->stop();
        source_->close();
        sourceOpen_ = false;
    }
    vmc_.sendNotTracking();
    vmc_.close();
    const Status closed = bvh_.isOpen() ? bvh_.close() : Status::ok();
    JsonWriter json(line_, sizeof(line_));
    json.beginObject(true);
    json.key("event"), json.string("stop");
    json.key("reason"), json.string(reason);
    json.key("frames"), json.integer(stats_.frames);
    json.endObject();
    if (json.isOk() && running_) (void)writeLine(json.text(), json.length());
    running_ = false;
    if (json_ && !jsonIsStdout_) std::fclose(json_);
    json_ = nullptr;
    return closed;
}

}  // namespace eigentrack::firmware
