// eigentrackd's loop (firmware::Daemon, run in this process) with faults
// injected at the camera: a fake V4L2 device behind hal::DeviceOps
// (tests/hal_fake_device.hpp) plays CMU 131_01 rendered at 160 x 120 and,
// on cue, goes away and comes back, comes back at another size, delivers
// short buffers, duplicates, frames out of order, with gaps or late, and a
// frame of noise or of constant grey. The daemon must keep running, report
// each fault once when it starts and once when it clears (exact lines on
// the JSON output and on stderr), never track a frame that repeats or goes
// back in time, and track again after the fault as well as before it.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "eigentrack/bvh.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/firmware/daemon.hpp"
#include "eigentrack/host/evaluation.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/shape.hpp"
#include "hal_fake_device.hpp"
#include "rendered_clip.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;
using test::Event;
using test::FakeDevice;

constexpr int kWidth = 160, kHeight = 120, kClipFrames = 80;

struct Scene {
    test::RenderedClip clip;
    std::string dir;
};

// Rendered once for the whole program: camera.json, shape.json and the
// truth (whose first frame is the initial pose) on disk.
const Scene &scene()
{
    static Scene *s = [] {
        auto *made = new Scene;
        made->dir = test::makeTempDir("fault-daemon");
        made->clip = test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, kClipFrames, kWidth, kHeight);
        EXPECT_TRUE(saveCamera((made->dir + "/camera.json").c_str(), made->clip.camera));
        EXPECT_TRUE(saveShape((made->dir + "/shape.json").c_str(), made->clip.motion.skeleton, made->clip.shape));
        host::saveMotion(made->dir + "/truth.bvh", made->clip.motion);
        return made;
    }();
    return *s;
}

std::vector<std::string> readLines(const std::string &path)
{
    std::vector<std::string> out;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
}

std::vector<std::string> linesWith(const std::vector<std::string> &lines, const std::string &text)
{
    std::vector<std::string> out;
    for (const std::string &l : lines)
        if (l.find(text) != std::string::npos) out.push_back(l);
    return out;
}

long long field(const std::string &line, const std::string &key)
{
    const std::size_t at = line.find("\"" + key + "\":");
    return at == std::string::npos ? -1 : std::atoll(line.c_str() + at + key.size() + 3);
}

class FaultDaemon : public ::testing::Test {
protected:
    FakeDevice device;  // outlives the daemon, which calls it
    std::unique_ptr<firmware::Daemon> daemon = std::make_unique<firmware::Daemon>();
    std::string stem;
    std::vector<std::uint8_t> picture = std::vector<std::uint8_t>(kWidth * kHeight);

    void SetUp() override
    {
        device.formats = {V4L2_PIX_FMT_GREY};
        device.width = kWidth;
        device.height = kHeight;
        device.realTime = true;
        device.painter = [this](std::uint32_t, std::uint8_t *luma, int stride) {
            for (int y = 0; y < kHeight; ++y) std::memcpy(luma + y * stride, &picture[y * kWidth], kWidth);
        };
        stem = scene().dir + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
    }

    void start(const std::vector<std::string> &sets = {})
    {
        const Scene &s = scene();
        auto config = std::make_unique<firmware::DaemonConfig>();
        std::vector<std::string> all = {"source=v4l2:/dev/fake",
                                        "capture.width=160",
                                        "capture.height=120",
                                        "capture.frame_timeout_ms=1",
                                        "model.camera=" + s.dir + "/camera.json",
                                        "model.skeleton=" + s.dir + "/truth.bvh",
                                        "model.shape=" + s.dir + "/shape.json",
                                        "output.json=" + stem + ".jsonl",
                                        "output.bvh=" + stem + ".bvh",
                                        "output.vmc_port=0",
                                        "output.stats_seconds=0",
                                        "faults.reopen_min_ms=2",
                                        "faults.reopen_max_ms=8"};
        all.insert(all.end(), sets.begin(), sets.end());
        for (const std::string &set : all) ASSERT_TRUE(firmware::applyOverride(set.c_str(), *config)) << set;
        daemon->setDeviceOps(device.ops());
        const Status ready = daemon->setUp(*config);
        ASSERT_TRUE(ready) << ready.message();
    }

    // The camera captures clip frame f (with event e) and the loop takes it.
    void deliver(int f, Event e = Event::Frame)
    {
        const auto &frame = scene().clip.frames[f];
        picture.assign(frame.begin(), frame.end());
        device.script.push_back(e);
        const Status stepped = daemon->step();
        ASSERT_TRUE(stepped) << stepped.message();
    }
    void deliverPicture(const std::vector<std::uint8_t> &p)
    {
        picture = p;
        device.script.push_back(Event::Frame);
        ASSERT_TRUE(daemon->step());
    }
    void stop() { ASSERT_TRUE(daemon->shutDown("test done")); }

    std::vector<std::string> output() const { return readLines(stem + ".jsonl"); }
    std::vector<std::string> faultLines() const { return linesWith(output(), "{\"event\":\"fault"); }
    std::vector<long long> sequences() const
    {
        std::vector<long long> out;
        for (const std::string &l : linesWith(output(), "{\"frame\":")) out.push_back(field(l, "sequence"));
        return out;
    }
};

TEST_F(FaultDaemon, ACameraRemovedMidStreamIsReportedOnceReopenedWithBackoffAndTracked)
{
    start();
    ::testing::internal::CaptureStderr();
    for (int f = 0; f < 10; ++f) deliver(f);
    device.script.push_back(Event::Enodev);  // unplugged: every call fails from now on
    ASSERT_TRUE(daemon->step());
    EXPECT_EQ(daemon->reopenDelayMs(), 2);
    // Still unplugged: each failed try doubles the wait, up to the maximum.
    const int opened = device.openAttempts;
    std::vector<int> delays;
    for (int i = 0; i < 400 && device.openAttempts < opened + 4; ++i) {
        const int before = device.openAttempts;
        ASSERT_TRUE(daemon->step());
        if (device.openAttempts > before) delays.push_back(daemon->reopenDelayMs());
    }
    EXPECT_EQ(delays, (std::vector<int>{4, 8, 8, 8}));
    // Plugged in again: the next try opens it, and tracking goes on.
    device.gone = false;
    device.script.clear();
    for (int i = 0; i < 400 && daemon->faultActive(firmware::Fault::SourceLost); ++i) ASSERT_TRUE(daemon->step());
    EXPECT_FALSE(daemon->faultActive(firmware::Fault::SourceLost));
    for (int f = 14; f < 40; ++f) deliver(f);
    stop();
    const std::string err = ::testing::internal::GetCapturedStderr();

    EXPECT_EQ(faultLines(), (std::vector<std::string>{
                                "{\"event\":\"fault\",\"fault\":\"source_lost\",\"frame\":10,\"message\":\"/dev/fake "
                                "(fake camera): VIDIOC_DQBUF: device has gone (unplugged?); reopening in 2 ms, "
                                "backing off to every 8 ms\"}",
                                "{\"event\":\"fault_cleared\",\"fault\":\"source_lost\",\"frame\":10,"
                                "\"occurrences\":5}"}));
    std::vector<std::string> errLines;
    for (std::size_t at = 0, end; (end = err.find('\n', at)) != std::string::npos; at = end + 1)
        if (err.compare(at, 18, "eigentrackd: fault") == 0) errLines.push_back(err.substr(at, end - at));
    EXPECT_EQ(errLines, (std::vector<std::string>{
                            "eigentrackd: fault source_lost at frame 10: /dev/fake (fake camera): VIDIOC_DQBUF: device "
                            "has gone (unplugged?); reopening in 2 ms, backing off to every 8 ms",
                            "eigentrackd: fault source_lost cleared at frame 10 after 5 occurrences"}));
    const firmware::DaemonStats &stats = daemon->stats();
    EXPECT_EQ(stats.frames, 36);
    EXPECT_EQ(stats.sourceFaults, 1);
    EXPECT_EQ(stats.reopened, 1);
    EXPECT_EQ(stats.divergences, 0);
    EXPECT_EQ(sequences().size(), 36u);
}

std::string faultLine(const char *fault, int frame, const std::string &message)
{
    return "{\"event\":\"fault\",\"fault\":\"" + std::string(fault) + "\",\"frame\":" + std::to_string(frame) +
           ",\"message\":\"" + message + "\"}";
}

std::string clearedLine(const char *fault, int frame, int occurrences)
{
    return "{\"event\":\"fault_cleared\",\"fault\":\"" + std::string(fault) + "\",\"frame\":" + std::to_string(frame) +
           ",\"occurrences\":" + std::to_string(occurrences) + "}";
}

std::vector<std::string> stderrFaultLines(const std::string &err)
{
    std::vector<std::string> out;
    for (std::size_t at = 0, end; (end = err.find('\n', at)) != std::string::npos; at = end + 1)
        if (err.compare(at, 18, "eigentrackd: fault") == 0) out.push_back(err.substr(at, end - at));
    return out;
}

TEST_F(FaultDaemon, DuplicatesAndBackwardsFramesAreDiscardedGapsAndLateFramesNotedEachOnce)
{
    start();
    for (int f = 0; f < 5; ++f) deliver(f);
    deliver(4, Event::Duplicate);   // frame 4 again: same number, same time
    for (int f = 5; f < 8; ++f) deliver(f);
    deliver(6, Event::Backwards);   // frame 6 again, after frame 7
    for (int f = 8; f < 11; ++f) deliver(f);
    deliver(14, Event::Gap);        // 11, 12 and 13 never came
    for (int f = 15; f < 27; ++f) deliver(f);
    // The camera stalls; its next frame was captured 290 ms before it arrives.
    timespec stall{0, 300 * 1000 * 1000};
    nanosleep(&stall, nullptr);
    device.lateUs = 290000;
    deliver(27, Event::Late);
    for (int f = 28; f < 40; ++f) deliver(f);
    stop();

    const std::vector<std::string> faults = faultLines();
    ASSERT_EQ(faults.size(), 8u);
    EXPECT_EQ(faults[0].rfind("{\"event\":\"fault\",\"fault\":\"duplicate_frame\",\"frame\":5,\"message\":\"/dev/fake "
                              "(fake camera): frame 4 (timestamp ", 0), 0u) << faults[0];
    EXPECT_NE(faults[0].find(" ns) was delivered again: discarded\"}"), std::string::npos) << faults[0];
    EXPECT_EQ(faults[1], faultLine("out_of_order", 8, "/dev/fake (fake camera): frame 6 was captured 33.3 ms before "
                                                      "frame 7, which came first: discarded"));
    EXPECT_EQ(faults[2], faultLine("frames_dropped", 11, "/dev/fake (fake camera): frame 14 follows frame 10: 3 frames "
                                                         "missing"));
    EXPECT_EQ(faults[3], clearedLine("duplicate_frame", 14, 1));
    EXPECT_EQ(faults[4], clearedLine("out_of_order", 17, 1));
    EXPECT_EQ(faults[5], clearedLine("frames_dropped", 21, 1));
    EXPECT_EQ(faults[6].rfind("{\"event\":\"fault\",\"fault\":\"late_frame\",\"frame\":24,\"message\":\"/dev/fake "
                              "(fake camera): frame 27 arrived 2", 0), 0u) << faults[6];
    EXPECT_NE(faults[6].find(" ms after its capture (more than 250 ms)\"}"), std::string::npos) << faults[6];
    EXPECT_EQ(faults[7], clearedLine("late_frame", 34, 1));

    // Neither the repeated frame 4 nor the old frame 6 was tracked.
    std::vector<long long> expected;
    for (int s = 0; s < 40; ++s)
        if (s < 11 || s > 13) expected.push_back(s);
    EXPECT_EQ(sequences(), expected);
    const firmware::DaemonStats &stats = daemon->stats();
    EXPECT_EQ(stats.frames, 37);
    EXPECT_EQ(stats.duplicates, 1);
    EXPECT_EQ(stats.outOfOrder, 1);
    EXPECT_EQ(stats.gaps, 1);
    EXPECT_EQ(stats.lateFrames, 1);
    EXPECT_EQ(stats.dropped, 3);  // the source's count: the old frame 6 caused none
    EXPECT_EQ(stats.divergences, 0);
    const std::string last = output().back();
    EXPECT_EQ(last, "{\"event\":\"stop\",\"reason\":\"test done\",\"frames\":37}");
}

TEST_F(FaultDaemon, AFaultThatPersistsForManyFramesGivesOneLineWhenItStartsAndOneWhenItClears)
{
    start();
    ::testing::internal::CaptureStderr();
    for (int f = 0; f < 5; ++f) deliver(f);
    for (int i = 0; i < 30; ++i) deliver(5, Event::ShortFrame);  // the camera sends half frames
    for (int f = 5; f < 25; ++f) deliver(f, f % 2 ? Event::Frame : Event::Gap);  // then drops some, often
    for (int f = 25; f < 37; ++f) deliver(f);
    stop();
    const std::string err = ::testing::internal::GetCapturedStderr();

    const std::string shortFrame = "/dev/fake (fake camera): VIDIOC_DQBUF: frame 5 (buffer 1) holds 9600 bytes, a 160 x "
                                   "120 GREY frame needs 19200: skipped";
    // The 30 numbers the short frames used up are no gap; the first real
    // one follows frame 35.
    const std::string gap = "/dev/fake (fake camera): frame 39 follows frame 35: 3 frames missing";
    EXPECT_EQ(faultLines(), (std::vector<std::string>{faultLine("corrupt_frame", 5, shortFrame),
                                                      faultLine("frames_dropped", 6, gap),
                                                      clearedLine("corrupt_frame", 14, 30),
                                                      clearedLine("frames_dropped", 34, 10)}));
    EXPECT_EQ(stderrFaultLines(err),
              (std::vector<std::string>{"eigentrackd: fault corrupt_frame at frame 5: " + shortFrame,
                                        "eigentrackd: fault frames_dropped at frame 6: " + gap,
                                        "eigentrackd: fault corrupt_frame cleared at frame 14 after 30 occurrences",
                                        "eigentrackd: fault frames_dropped cleared at frame 34 after 10 occurrences"}));
    const firmware::DaemonStats &stats = daemon->stats();
    EXPECT_EQ(stats.frames, 37);
    EXPECT_EQ(stats.errorFrames, 30);
    EXPECT_EQ(stats.gaps, 10);
    EXPECT_EQ(stats.dropped, 30);
}

TEST_F(FaultDaemon, ACameraThatComesBackAtAnotherSizeIsRefusedNamingTheSizesUntilItIsRight)
{
    start();
    for (int f = 0; f < 5; ++f) deliver(f);
    device.script.push_back(Event::Enodev);
    ASSERT_TRUE(daemon->step());
    device.gone = false;
    device.script.clear();
    device.width = 320;
    device.height = 240;
    const int opened = device.openAttempts;
    for (int i = 0; i < 400 && device.openAttempts < opened + 3; ++i) ASSERT_TRUE(daemon->step());
    ASSERT_EQ(device.openAttempts, opened + 3);
    EXPECT_TRUE(daemon->faultActive(firmware::Fault::SourceLost));
    device.width = kWidth;
    device.height = kHeight;
    for (int i = 0; i < 400 && daemon->faultActive(firmware::Fault::SourceLost); ++i) ASSERT_TRUE(daemon->step());
    for (int f = 5; f < 17; ++f) deliver(f);
    stop();
    EXPECT_EQ(faultLines(),
              (std::vector<std::string>{
                  faultLine("source_lost", 5, "/dev/fake (fake camera): VIDIOC_DQBUF: device has gone (unplugged?); "
                                              "reopening in 2 ms, backing off to every 8 ms"),
                  faultLine("wrong_size", 5, "/dev/fake (fake camera): frames of 320 x 240, but " + scene().dir +
                                                 "/camera.json says 160 x 120"),
                  clearedLine("source_lost", 5, 4), clearedLine("wrong_size", 14, 3)}));
    EXPECT_EQ(daemon->stats().frames, 17);
    EXPECT_EQ(daemon->stats().reopened, 1);
}

// Mean MPJPE (mm) of frames [first, last] of a recording against the truth.
double meanError(const host::Evaluation &e, int first, int last)
{
    double sum = 0;
    for (int f = first; f <= last; ++f) sum += e.frames[f].mpjpeMm;
    return sum / (last - first + 1);
}

host::Evaluation score(const std::string &bvh)
{
    host::EvaluationOptions options;
    options.mmPerUnit = scene().clip.shape.mmPerUnit;
    return host::evaluate(scene().clip.motion, host::loadMotion(bvh), options);
}

TEST_F(FaultDaemon, AReacquisitionThatMovesTheBodyIsNoDivergence)
{
    // The person is seen 0.8 m to the side from frame 20 on: the tracker's
    // re-acquisition moves the body after them, a root step over
    // faults.max_root_step_m (0.5 m) that the daemon must not undo.
    static const test::RenderedClip jumped =
        test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, 40, kWidth, kHeight, 20, 800.0);
    start();
    for (int f = 0; f < jumped.frameCount(); ++f) {
        picture = jumped.frames[f];
        device.script.push_back(Event::Frame);
        ASSERT_TRUE(daemon->step());
    }
    stop();
    const std::vector<std::string> lines = output();
    const std::vector<std::string> reacquired = linesWith(lines, "\"reacquired\":true");
    std::printf("jump of 0.8 m at frame 20: %zu frames re-acquired, %zu fault lines\n", reacquired.size(),
                faultLines().size());
    ASSERT_FALSE(reacquired.empty());
    EXPECT_TRUE(linesWith(lines, "\"fault\":\"diverged\"").empty());
    // The body ends near the stepped person: the last pose's root, 0.8 m
    // along the camera's x axis from the steps-free truth. Measured: 183 mm
    // (session 15), 219 mm with the root's rotation prior (session 17); a
    // daemon that undoes the move leaves it 780 mm off.
    const host::Motion tracked = host::loadMotion(stem + ".bvh");
    ASSERT_EQ(tracked.frameCount(), jumped.frameCount());
    Pose last = Pose::rest(tracked.skeleton);
    poseFromChannels(tracked.skeleton, tracked.frames.back().data(), last);
    const Pose truth = jumped.truth(jumped.frameCount() - 1);
    const Eigen::Vector3d step =
        jumped.camera.R.transpose() * Eigen::Vector3d(800.0 / jumped.shape.mmPerUnit, 0, 0);
    const double offMm = (last.translation[0] - truth.translation[0] - step).norm() * jumped.shape.mmPerUnit;
    std::printf("root at the last frame: %.0f mm from the stepped person\n", offMm);
    EXPECT_LT(offMm, 300.0);
}

TEST_F(FaultDaemon, AFrameOfNoiseAndOneOfConstantGreyAreDetectedResetAndTrackingRecovers)
{
    constexpr int kNoise = 30, kGrey = 55;
    std::mt19937 random(7);
    std::vector<std::uint8_t> noise(kWidth * kHeight), grey(kWidth * kHeight, 128);
    for (std::uint8_t &p : noise) p = static_cast<std::uint8_t>(random() & 0xff);

    // The same clip without faults, for reference.
    const std::string faultStem = stem;
    stem += "-clean";
    start();
    for (int f = 0; f < kClipFrames; ++f) deliver(f);
    stop();
    const host::Evaluation clean = score(stem + ".bvh");

    stem = faultStem;
    daemon = std::make_unique<firmware::Daemon>();
    device = FakeDevice();
    SetUp();
    start();
    for (int f = 0; f < kClipFrames; ++f) {
        if (f == kNoise) deliverPicture(noise);
        else if (f == kGrey) deliverPicture(grey);
        else deliver(f);
    }
    stop();
    const host::Evaluation faulty = score(stem + ".bvh");

    // The IoU before the fault is the tracker's (0.5-0.6 here), so the
    // lines are checked around it.
    const std::vector<std::string> faults = faultLines();
    ASSERT_EQ(faults.size(), 4u);
    const std::string vanished = "the silhouette vanished: IoU 0.00 after 0.";
    const std::string rest = ", the tracker's loss bound is 0.10: tracking starts again from the last good pose\"}";
    for (int i : {0, 2}) {
        const std::string start = faultLine("diverged", i == 0 ? kNoise : kGrey, vanished);
        EXPECT_EQ(faults[i].rfind(start.substr(0, start.size() - 2), 0), 0u) << faults[i];
        EXPECT_EQ(faults[i].size(), start.size() - 2 + 2 + rest.size()) << faults[i];
        EXPECT_EQ(faults[i].substr(faults[i].size() - rest.size()), rest) << faults[i];
    }
    EXPECT_EQ(faults[1], clearedLine("diverged", kNoise + 10, 1));
    EXPECT_EQ(faults[3], clearedLine("diverged", kGrey + 10, 1));
    EXPECT_EQ(daemon->stats().divergences, 2);
    // Recovery: the error after each fault against the clean run's over
    // the same frames. Without the reset (measured before it existed) it
    // stayed at 2.0-2.3 times the clean run's to the end. With it, the
    // ratio moves by ±0.3 with any change to the tracker (a walker tracked
    // again from a pose 10 frames old: 1.28-1.67 over the four variants of
    // the floor and root-velocity terms measured in December 2026; 1.81
    // after the noise with the ground cue), so the bound separates
    // "recovered" from "not", not one tracker from another.
    const double before = meanError(faulty, 20, kNoise - 1);
    const double afterNoise = meanError(faulty, kNoise + 11, kGrey - 1);
    const double afterGrey = meanError(faulty, kGrey + 11, kClipFrames - 1);
    const double cleanAfterNoise = meanError(clean, kNoise + 11, kGrey - 1);
    const double cleanAfterGrey = meanError(clean, kGrey + 11, kClipFrames - 1);
    std::printf("MPJPE: before %.1f mm (clean %.1f); frames %d-%d after the noise %.1f (clean %.1f); frames %d-%d "
                "after the grey %.1f (clean %.1f)\n",
                before, meanError(clean, 20, kNoise - 1), kNoise + 11, kGrey - 1, afterNoise, cleanAfterNoise,
                kGrey + 11, kClipFrames - 1, afterGrey, cleanAfterGrey);
    EXPECT_EQ(before, meanError(clean, 20, kNoise - 1));
    EXPECT_LT(afterNoise, 1.9 * cleanAfterNoise);
    EXPECT_LT(afterGrey, 1.9 * cleanAfterGrey);
}

}  // namespace
