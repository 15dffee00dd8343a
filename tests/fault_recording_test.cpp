// The BVH recording is never corrupt, whenever eigentrackd stops, and a
// damaged or cut video is survived (docs/firmware.md, "Stopping"):
//
// - a crash (SIGKILL, power kept) after any frame leaves a BVH that the
//   core's BvhReader reads, holding exactly the frames up to the last
//   flush (a multiple of output.bvh_flush_frames), each as written;
// - SIGINT or SIGTERM after any number of frames, N = 0 included, leaves a
//   BVH with exactly the frames output;
// - a Y4M file cut at every frame boundary, mid-frame and mid-frame-header,
//   or with a damaged FRAME marker, is tracked to its end: the damage is
//   reported once, naming the file and the frame, and the BVH holds every
//   whole frame.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "eigentrack/bvh.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/firmware/daemon.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/y4m.hpp"
#include "rendered_clip.hpp"
#include "test_data.hpp"

#ifdef EIGENTRACK_TEST_EMULATOR
#define EIGENTRACK_TEST_EMULATOR_WORDS EIGENTRACK_TEST_EMULATOR
#else
#define EIGENTRACK_TEST_EMULATOR_WORDS ""
#endif

namespace {

using namespace eigentrack;

constexpr int kFrames = 12;
constexpr int kFlush = 4;

struct Sequence {
    std::string dir;
    std::string video;  // kFrames frames of CMU 131_01, 160 x 120, Cmono
    std::string bytes;  // its contents
    std::int64_t headerBytes = 0, frameBytes = 0;
};

const Sequence &sequence()
{
    static Sequence *s = [] {
        auto *made = new Sequence;
        made->dir = test::makeTempDir("fault-recording");
        made->video = made->dir + "/video.y4m";
        const test::RenderedClip clip = test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, kFrames, 160, 120);
        Y4mWriter video;
        EXPECT_TRUE(video.open(made->video.c_str(), 160, 120, 30, 1, Y4mColour::Mono));
        for (int f = 0; f < clip.frameCount(); ++f) EXPECT_TRUE(video.writeFrame(clip.frame(f)));
        EXPECT_TRUE(video.close());
        EXPECT_TRUE(saveCamera((made->dir + "/camera.json").c_str(), clip.camera));
        EXPECT_TRUE(saveShape((made->dir + "/shape.json").c_str(), clip.motion.skeleton, clip.shape));
        BvhWriter truth;
        EXPECT_TRUE(truth.open((made->dir + "/truth.bvh").c_str(), clip.motion.skeleton, 1.0 / 30));
        EXPECT_TRUE(truth.writeFrame(clip.motion.frames[0].data()));
        EXPECT_TRUE(truth.close());
        std::ifstream in(made->video, std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        made->bytes = text.str();
        Y4mReader reader;
        EXPECT_TRUE(reader.open(made->video.c_str()));
        made->headerBytes = reader.headerBytes();
        made->frameBytes = 6 + reader.frameDataBytes();
        return made;
    }();
    return *s;
}

std::vector<std::string> baseSets(const std::string &video, const std::string &stem)
{
    const Sequence &s = sequence();
    return {"source=file:" + video,
            "capture.paced=false",
            "model.camera=" + s.dir + "/camera.json",
            "model.skeleton=" + s.dir + "/truth.bvh",
            "model.shape=" + s.dir + "/shape.json",
            "output.json=" + stem + ".jsonl",
            "output.bvh=" + stem + ".bvh",
            "output.bvh_flush_frames=" + std::to_string(kFlush),
            "output.vmc_port=0",
            "output.stats_seconds=0"};
}

std::unique_ptr<firmware::DaemonConfig> configFor(const std::vector<std::string> &sets)
{
    auto config = std::make_unique<firmware::DaemonConfig>();
    for (const std::string &set : sets) EXPECT_TRUE(firmware::applyOverride(set.c_str(), *config)) << set;
    return config;
}

// The BVH on disk, as BvhReader reads it: its frames, or the error.
struct Recording {
    std::vector<std::vector<double>> frames;
    std::string error;
};

Recording readBvh(const std::string &path)
{
    Recording r;
    auto reader = std::make_unique<BvhReader>();
    Status status = reader->open(path.c_str());
    if (!status) return r.error = status.message(), r;
    for (int f = 0; f < reader->frameCount(); ++f) {
        std::vector<double> c(static_cast<std::size_t>(reader->skeleton().channelCount()));
        status = reader->readFrame(c.data());
        if (!status) return r.error = status.message(), r;
        r.frames.push_back(c);
    }
    return r;
}

std::vector<std::string> readLines(const std::string &path)
{
    std::vector<std::string> out;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
}

int count(const std::vector<std::string> &lines, const std::string &text)
{
    int n = 0;
    for (const std::string &l : lines) n += l.find(text) != std::string::npos;
    return n;
}

TEST(FaultRecording, AfterEveryFrameTheFileOnDiskIsAValidBvhUpToTheLastFlush)
{
    // What a crash leaves is what the kernel has: the file read while the
    // daemon still holds it open, its stdio buffer unwritten.
    const std::string stem = sequence().dir + "/crash";
    auto daemon = std::make_unique<firmware::Daemon>();
    ASSERT_TRUE(daemon->setUp(*configFor(baseSets(sequence().video, stem))));
    std::vector<Recording> onDisk;
    onDisk.push_back(readBvh(stem + ".bvh"));
    for (int n = 1; n <= kFrames; ++n) {
        ASSERT_TRUE(daemon->step());
        onDisk.push_back(readBvh(stem + ".bvh"));
    }
    ASSERT_TRUE(daemon->shutDown("test done"));
    const Recording complete = readBvh(stem + ".bvh");
    ASSERT_EQ(complete.error, "");
    ASSERT_EQ(complete.frames.size(), static_cast<std::size_t>(kFrames));
    for (int n = 0; n <= kFrames; ++n) {
        SCOPED_TRACE("crash after " + std::to_string(n) + " frames");
        ASSERT_EQ(onDisk[n].error, "");
        ASSERT_EQ(onDisk[n].frames.size(), static_cast<std::size_t>(n / kFlush * kFlush));
        for (std::size_t f = 0; f < onDisk[n].frames.size(); ++f) EXPECT_EQ(onDisk[n].frames[f], complete.frames[f]);
    }
}

TEST(FaultRecording, StoppingAfterAnyNumberOfFramesLeavesExactlyThoseFrames)
{
    // The loop's way out on SIGINT/SIGTERM (Daemon::run), after N frames.
    for (int n = 0; n <= kFrames; ++n) {
        SCOPED_TRACE("stopped after " + std::to_string(n) + " frames");
        const std::string stem = sequence().dir + "/stop" + std::to_string(n);
        auto daemon = std::make_unique<firmware::Daemon>();
        ASSERT_TRUE(daemon->setUp(*configFor(baseSets(sequence().video, stem))));
        for (int i = 0; i < n; ++i) ASSERT_TRUE(daemon->step());
        ASSERT_TRUE(daemon->shutDown("stopped by a signal"));
        const Recording r = readBvh(stem + ".bvh");
        ASSERT_EQ(r.error, "");
        EXPECT_EQ(r.frames.size(), static_cast<std::size_t>(n));
    }
}

// eigentrackd as systemd runs it, stopped by a real signal once its JSON
// output shows `frames` frames; returns the frame lines and the exit status.
pid_t spawnDaemon(const std::string &stem, const std::vector<std::string> &extra)
{
    std::vector<std::string> args = {EIGENTRACKD_PATH};
    std::vector<std::string> sets = baseSets(sequence().video, stem);
    sets.insert(sets.end(), extra.begin(), extra.end());
    for (const std::string &s : sets) args.insert(args.end(), {"--set", s});
    const pid_t pid = fork();
    if (pid == 0) {
        freopen((stem + ".err").c_str(), "w", stderr);
        freopen("/dev/null", "w", stdout);
        std::vector<char *> argv;
        for (const std::string &a : args) argv.push_back(const_cast<char *>(a.c_str()));
        argv.push_back(nullptr);
        execv(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

int waitUntilFrames(const std::string &jsonl, int frames)
{
    for (int i = 0; i < 1000; ++i) {
        const std::vector<std::string> lines = readLines(jsonl);
        if (count(lines, "{\"event\":\"start\"") > 0 && count(lines, "{\"frame\":") >= frames) return 0;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
}

int exitStatus(pid_t pid)
{
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(FaultRecording, SigintAndSigtermAtAnyPointLeaveACompleteBvh)
{
    // These start eigentrackd as a process and signal it; under qemu-user
    // the daemon does not come up within the test's wait. The native build
    // runs them; the recording code is the same.
    if (std::string(EIGENTRACK_TEST_EMULATOR_WORDS).size() > 0) GTEST_SKIP() << "cross build: run natively";
    // Looping, so the run lasts until the signal, whenever it comes.
    int run = 0;
    for (int signal : {SIGINT, SIGTERM})
        for (int frames : {0, 1, 5, 23}) {
            SCOPED_TRACE(std::string(signal == SIGINT ? "SIGINT" : "SIGTERM") + " after " + std::to_string(frames));
            const std::string stem = sequence().dir + "/signal" + std::to_string(run++);
            const pid_t pid = spawnDaemon(stem, {"capture.loop=true"});
            ASSERT_EQ(waitUntilFrames(stem + ".jsonl", frames), 0);
            kill(pid, signal);
            ASSERT_EQ(exitStatus(pid), 0);
            const std::vector<std::string> log = readLines(stem + ".jsonl");
            const int written = count(log, "{\"frame\":");
            EXPECT_GE(written, frames);
            EXPECT_EQ(log.back(), "{\"event\":\"stop\",\"reason\":\"stopped by a signal\",\"frames\":" +
                                      std::to_string(written) + "}");
            const Recording r = readBvh(stem + ".bvh");
            ASSERT_EQ(r.error, "");
            EXPECT_EQ(static_cast<int>(r.frames.size()), written);
        }
}

TEST(FaultRecording, SigkillAtAnyPointLeavesAValidBvhUpToTheLastFlush)
{
    // These start eigentrackd as a process and signal it; under qemu-user
    // the daemon does not come up within the test's wait. The native build
    // runs them; the recording code is the same.
    if (std::string(EIGENTRACK_TEST_EMULATOR_WORDS).size() > 0) GTEST_SKIP() << "cross build: run natively";
    int run = 0;
    for (int frames : {0, 3, 9, 26}) {
        SCOPED_TRACE("SIGKILL after " + std::to_string(frames));
        const std::string stem = sequence().dir + "/kill" + std::to_string(run++);
        const pid_t pid = spawnDaemon(stem, {"capture.loop=true"});
        ASSERT_EQ(waitUntilFrames(stem + ".jsonl", frames), 0);
        kill(pid, SIGKILL);
        ASSERT_EQ(exitStatus(pid), 128 + SIGKILL);
        // A frame goes to the BVH (flushed every kFlush) before its JSON line.
        const int lines = count(readLines(stem + ".jsonl"), "{\"frame\":");
        const Recording r = readBvh(stem + ".bvh");
        ASSERT_EQ(r.error, "");
        const int kept = static_cast<int>(r.frames.size());
        EXPECT_EQ(kept % kFlush, 0) << kept;
        EXPECT_GE(kept, lines / kFlush * kFlush);
        EXPECT_LE(kept, (lines + 1) / kFlush * kFlush);
    }
}

// The daemon on a damaged copy of the video, to its end.
struct DamagedRun {
    std::vector<std::string> faults;
    std::string stop;
    Recording bvh;
    Status ran;
};

DamagedRun runOn(const std::string &bytes, const std::string &name)
{
    const std::string video = sequence().dir + "/" + name + ".y4m";
    const std::string stem = sequence().dir + "/" + name;
    test::writeFile(video, bytes);
    auto daemon = std::make_unique<firmware::Daemon>();
    DamagedRun d;
    d.ran = daemon->setUp(*configFor(baseSets(video, stem)));
    if (d.ran) {
        volatile std::sig_atomic_t stop = 0;
        d.ran = daemon->run(stop);
    }
    for (const std::string &l : readLines(stem + ".jsonl")) {
        if (l.rfind("{\"event\":\"fault", 0) == 0) d.faults.push_back(l);
        if (l.rfind("{\"event\":\"stop\"", 0) == 0) d.stop = l;
    }
    d.bvh = readBvh(stem + ".bvh");
    return d;
}

TEST(FaultRecording, AVideoCutAtEveryFrameBoundaryMidFrameOrMidHeaderIsTrackedToItsEnd)
{
    const Sequence &s = sequence();
    for (int whole = 1; whole < kFrames; ++whole)
        for (int into : {0, 3, 6, 5000}) {  // a boundary, the marker, the picture
            const std::int64_t cut = s.headerBytes + whole * s.frameBytes + into;
            SCOPED_TRACE("cut at byte " + std::to_string(cut));
            const std::string name = "cut" + std::to_string(cut);
            const DamagedRun d = runOn(s.bytes.substr(0, static_cast<std::size_t>(cut)), name);
            ASSERT_TRUE(d.ran) << d.ran.message();
            ASSERT_EQ(d.bvh.error, "");
            EXPECT_EQ(d.bvh.frames.size(), static_cast<std::size_t>(whole));
            EXPECT_EQ(d.stop.rfind("{\"event\":\"stop\",\"reason\":\"" + s.dir + "/" + name + ".y4m: end of stream", 0),
                      0u) << d.stop;
            if (into == 0) {
                EXPECT_TRUE(d.faults.empty());
                continue;
            }
            ASSERT_EQ(d.faults.size(), 1u);
            const std::string where = s.dir + "/" + name + ".y4m: frame " + std::to_string(whole);
            const std::string what = into < 6 ? " header truncated at byte " + std::to_string(cut)
                                              : " truncated at byte " + std::to_string(cut) +
                                                    " (expected 19200 bytes of frame data)";
            EXPECT_EQ(d.faults[0], "{\"event\":\"fault\",\"fault\":\"corrupt_frame\",\"frame\":" + std::to_string(whole) +
                                       ",\"message\":\"" + where + what + "\"}");
        }
}

TEST(FaultRecording, ADamagedFrameMarkerMidVideoIsReportedOnceAndTheRestTracked)
{
    const Sequence &s = sequence();
    std::string bytes = s.bytes;
    const std::int64_t frame5 = s.headerBytes + 5 * s.frameBytes;
    bytes[static_cast<std::size_t>(frame5 + 2)] = 'X';  // "FRXME"
    const DamagedRun d = runOn(bytes, "marker");
    ASSERT_TRUE(d.ran) << d.ran.message();
    ASSERT_EQ(d.bvh.error, "");
    EXPECT_EQ(d.bvh.frames.size(), static_cast<std::size_t>(kFrames - 1));
    char expected[512];
    std::snprintf(expected, sizeof(expected),
                  "{\"event\":\"fault\",\"fault\":\"corrupt_frame\",\"frame\":5,\"message\":\"%s/marker.y4m: frame 5: "
                  "bad FRAME marker at byte %lld (0x58; the frame starts at byte %lld)\"}",
                  s.dir.c_str(), static_cast<long long>(frame5 + 2), static_cast<long long>(frame5));
    EXPECT_EQ(d.faults, std::vector<std::string>{expected});
}

}  // namespace
