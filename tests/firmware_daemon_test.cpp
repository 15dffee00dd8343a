// eigentrackd end to end, as a user runs it: on a sequence rendered by
// `eigentrack render`, it writes the BVH that `eigentrack track` writes,
// frame for frame, and a VMC stream that an independent receiver decodes;
// SIGTERM leaves a complete BVH; divergence and a missing camera are
// reported once and handled. The fault injection proper is in
// tests/fault_daemon_test.cpp and tests/fault_recording_test.cpp.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "eigentrack/bvh.hpp"
#include "firmware_vmc_receiver.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

// Starts a program with stdout and stderr to files; returns its pid. In a
// cross build it runs under the emulator (EIGENTRACK_TEST_EMULATOR, words
// separated by blanks).
pid_t spawn(const std::vector<std::string> &args, const std::string &out, const std::string &err)
{
    std::vector<std::string> command;
    std::istringstream emulator(EIGENTRACK_TEST_EMULATOR);
    for (std::string word; emulator >> word;) command.push_back(word);
    command.insert(command.end(), args.begin(), args.end());
    const pid_t pid = fork();
    if (pid == 0) {
        freopen(out.c_str(), "w", stdout);
        freopen(err.c_str(), "w", stderr);
        std::vector<char *> argv;
        for (const std::string &a : command) argv.push_back(const_cast<char *>(a.c_str()));
        argv.push_back(nullptr);
        execvp(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

int waitExit(pid_t pid)
{
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run(const std::vector<std::string> &args, const std::string &logStem)
{
    return waitExit(spawn(args, logStem + ".out", logStem + ".err"));
}

std::string readText(const std::string &path)
{
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<std::string> lines(const std::string &path)
{
    std::vector<std::string> out;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
}

int countContaining(const std::vector<std::string> &lines, const std::string &text)
{
    int n = 0;
    for (const std::string &l : lines) n += l.find(text) != std::string::npos;
    return n;
}

struct Motion {
    int channels = 0;
    std::vector<std::vector<double>> frames;
    std::string error;
};

Motion readBvh(const std::string &path)
{
    Motion m;
    auto reader = std::make_unique<BvhReader>();
    Status status = reader->open(path.c_str());
    if (!status) return m.error = status.message(), m;
    m.channels = reader->skeleton().channelCount();
    for (int f = 0; f < reader->frameCount(); ++f) {
        std::vector<double> c(m.channels);
        status = reader->readFrame(c.data());
        if (!status) return m.error = status.message(), m;
        m.frames.push_back(c);
    }
    return m;
}

class FirmwareDaemon : public ::testing::Test {
protected:
    static constexpr int kFrames = 45;

    static void SetUpTestSuite()
    {
        dir_ = new std::string(test::makeTempDir("eigentrackd"));
        seq_ = new std::string(*dir_ + "/seq");
        ASSERT_EQ(run({EIGENTRACK_PATH, "render", "--motion", test::dataPath("cmu/131_01.bvh"), "--shape",
                       test::dataPath("cmu/shape.json"), "--out", *seq_, "--width", "160", "--height", "120",
                       "--fps", "30", "--seconds", "1.5"},
                      *dir_ + "/render"),
                  0)
            << readText(*dir_ + "/render.err");
        ASSERT_EQ(run({EIGENTRACK_PATH, "track", "--sequence", *seq_, "--out", *dir_ + "/tracked.bvh", "--quiet"},
                      *dir_ + "/track"),
                  0)
            << readText(*dir_ + "/track.err");
    }
    static void TearDownTestSuite()
    {
        delete dir_;
        delete seq_;
    }

    // eigentrackd on the rendered sequence with extra --set assignments.
    static std::vector<std::string> daemon(const std::vector<std::string> &sets)
    {
        std::vector<std::string> args = {EIGENTRACKD_PATH,
                                         "--source", "file:" + *seq_ + "/video.y4m",
                                         "--set", "model.camera=" + *seq_ + "/camera.json",
                                         "--set", "model.skeleton=" + *seq_ + "/truth.bvh",
                                         "--set", "model.shape=" + *seq_ + "/shape.json"};
        for (const std::string &s : sets) {
            args.push_back("--set");
            args.push_back(s);
        }
        return args;
    }

    static std::string *dir_;
    static std::string *seq_;
};

std::string *FirmwareDaemon::dir_ = nullptr;
std::string *FirmwareDaemon::seq_ = nullptr;

TEST_F(FirmwareDaemon, WritesTheBvhOfTheTrackToolFrameForFrameAndStreamsVmc)
{
    test::VmcReceiver receiver;
    const std::string stem = *dir_ + "/e2e";
    const int exit = run(daemon({"capture.paced=false", "output.bvh=" + stem + ".bvh", "output.json=" + stem + ".jsonl",
                                 "output.vmc_port=" + std::to_string(receiver.port())}),
                         stem);
    ASSERT_EQ(exit, 0) << readText(stem + ".err");

    const Motion tracked = readBvh(*dir_ + "/tracked.bvh");
    const Motion recorded = readBvh(stem + ".bvh");
    ASSERT_EQ(tracked.error, "");
    ASSERT_EQ(recorded.error, "");
    ASSERT_EQ(tracked.frames.size(), static_cast<std::size_t>(kFrames));
    ASSERT_EQ(recorded.frames.size(), tracked.frames.size());
    for (int f = 0; f < kFrames; ++f)
        for (int c = 0; c < tracked.channels; ++c)
            ASSERT_EQ(recorded.frames[f][c], tracked.frames[f][c]) << "frame " << f << " channel " << c;
    EXPECT_EQ(readText(stem + ".bvh"), readText(*dir_ + "/tracked.bvh"));  // the same bytes, even

    const std::vector<std::string> log = lines(stem + ".jsonl");
    EXPECT_EQ(countContaining(log, "{\"frame\":"), kFrames);
    EXPECT_EQ(log.front().rfind("{\"event\":\"start\"", 0), 0u) << log.front();
    EXPECT_NE(log.back().find("\"event\":\"stop\""), std::string::npos) << log.back();
    EXPECT_EQ(countContaining(log, "\"skipped\":0,\"features\""), kFrames);  // unpaced: nothing skipped
    EXPECT_EQ(countContaining(log, "\"reacquired\":"), kFrames);

    // One bundle per frame, then /VMC/Ext/OK 0.
    const std::vector<test::OscPacket> packets = receiver.receiveAll(300);
    ASSERT_EQ(packets.size(), static_cast<std::size_t>(kFrames + 1));
    for (int f = 0; f < kFrames; ++f) {
        const test::OscPacket &p = packets[f];
        ASSERT_TRUE(p.valid && p.bundle) << "packet " << f;
        ASSERT_EQ(p.messages.size(), 3u + 22u) << "packet " << f;
        const test::OscMessage &root = p.messages[2];
        ASSERT_EQ(root.address, "/VMC/Ext/Root/Pos");
        // CMU 131's root is Hips with position channels: the root position
        // is channels 0..2 in metres (data/cmu/shape.json: 56.444 mm per
        // unit), X mirrored.
        const double scale = 0.056444;
        EXPECT_NEAR(root.floats[0], -tracked.frames[f][0] * scale, 1e-5);
        EXPECT_NEAR(root.floats[1], tracked.frames[f][1] * scale, 1e-5);
        EXPECT_NEAR(root.floats[2], tracked.frames[f][2] * scale, 1e-5);
        EXPECT_EQ(p.messages[3].address, "/VMC/Ext/Bone/Pos");
    }
    EXPECT_FALSE(packets.back().bundle);
    EXPECT_EQ(packets.back().messages[0].address, "/VMC/Ext/OK");
    EXPECT_EQ(packets.back().messages[0].ints, std::vector<std::int32_t>{0});
}

TEST_F(FirmwareDaemon, SigtermLeavesACompleteBvh)
{
    const std::string stem = *dir_ + "/sigterm";
    const pid_t pid = spawn(daemon({"capture.loop=true", "output.bvh=" + stem + ".bvh", "output.bvh_flush_frames=100000",
                                    "output.json=" + stem + ".jsonl", "output.vmc_port=0"}),
                            stem + ".out", stem + ".err");
    // Paced at 30 fps: wait for a few frames, then stop it as systemd does.
    for (int i = 0; i < 200 && countContaining(lines(stem + ".jsonl"), "{\"frame\":") < 10; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    kill(pid, SIGTERM);
    ASSERT_EQ(waitExit(pid), 0) << readText(stem + ".err");
    const std::vector<std::string> log = lines(stem + ".jsonl");
    // Frame lines only: a fault event (a late frame on a slow machine) names a frame too.
    const int frames = countContaining(log, "{\"frame\":");
    EXPECT_GE(frames, 10);
    EXPECT_NE(log.back().find("\"reason\":\"stopped by a signal\""), std::string::npos) << log.back();
    const Motion recorded = readBvh(stem + ".bvh");
    ASSERT_EQ(recorded.error, "");
    EXPECT_EQ(static_cast<int>(recorded.frames.size()), frames);
}

TEST_F(FirmwareDaemon, DivergenceResetsToTheLastGoodPoseAndSaysSo)
{
    const std::string stem = *dir_ + "/diverge";
    // A residual bound no frame meets: every tracked frame counts as diverged.
    const int exit = run(daemon({"capture.paced=false", "faults.max_residual_grey=0.001", "output.json=" + stem + ".jsonl",
                                 "output.bvh=" + stem + ".bvh", "output.vmc_port=0"}),
                         stem);
    ASSERT_EQ(exit, 0) << readText(stem + ".err");
    const std::vector<std::string> log = lines(stem + ".jsonl");
    // One fault that never clears: one line, not one per frame. Each
    // divergence also starts the next frame afresh, so every other frame
    // is tracked, and diverges: 22 of them.
    EXPECT_EQ(countContaining(log, "{\"event\":\"fault"), 1);
    EXPECT_EQ(countContaining(log, "{\"event\":\"fault\",\"fault\":\"diverged\",\"frame\":1,\"message\":\"the "
                                   "brightness residual exploded: "), 1);
    EXPECT_EQ(countContaining(log, " grey levels, faults.max_residual_grey is 0.001: tracking starts again from the "
                                   "last good pose\"}"), 1);
    EXPECT_EQ(countContaining(log, "\"divergences\":22,"), 1);  // final_stats
    EXPECT_NE(log.back().find("\"frames\":45"), std::string::npos);
    // Every frame restarts from the initial pose: the output stays there.
    const Motion recorded = readBvh(stem + ".bvh");
    ASSERT_EQ(recorded.frames.size(), static_cast<std::size_t>(kFrames));
    for (int c = 0; c < recorded.channels; ++c) EXPECT_EQ(recorded.frames.back()[c], recorded.frames.front()[c]);
}

TEST_F(FirmwareDaemon, AMissingCameraIsReportedOnceWhileItIsRetried)
{
    // The backoff itself (10, 20, 40, 40 ms) is checked against a fake
    // device in tests/fault_daemon_test.cpp.
    const std::string stem = *dir_ + "/unplugged";
    std::vector<std::string> args = daemon({"faults.reopen_min_ms=10", "faults.reopen_max_ms=40",
                                            "output.json=" + stem + ".jsonl", "output.vmc_port=0"});
    args[2] = "v4l2:/dev/eigentrack-no-such-camera";
    const pid_t pid = spawn(args, stem + ".out", stem + ".err");
    for (int i = 0; i < 200 && countContaining(lines(stem + ".jsonl"), "source_lost") < 1; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // several tries
    kill(pid, SIGTERM);
    ASSERT_EQ(waitExit(pid), 0) << readText(stem + ".err");
    const std::vector<std::string> log = lines(stem + ".jsonl");
    EXPECT_EQ(countContaining(log, "{\"event\":\"fault"), 1);
    EXPECT_EQ(countContaining(log, "{\"event\":\"fault\",\"fault\":\"source_lost\",\"frame\":0,\"message\":\"/dev/"
                                   "eigentrack-no-such-camera: open failed: No such file or directory; reopening in "
                                   "10 ms, backing off to every 40 ms\"}"), 1);
    EXPECT_EQ(log.back(), "{\"event\":\"stop\",\"reason\":\"stopped by a signal\",\"frames\":0}");
    EXPECT_NE(readText(stem + ".err").find("eigentrackd: fault source_lost at frame 0: /dev/eigentrack-no-such-camera: "
                                           "open failed: No such file or directory; reopening in 10 ms"),
              std::string::npos);
}

TEST_F(FirmwareDaemon, AMissingFileOrBadConfigurationFailsWithOneLine)
{
    const std::string stem = *dir_ + "/missing";
    std::vector<std::string> args = daemon({"output.vmc_port=0", "output.json="});
    args[2] = "file:" + *dir_ + "/none.y4m";
    EXPECT_EQ(run(args, stem), 1);
    EXPECT_EQ(readText(stem + ".err"), "eigentrackd: " + *dir_ + "/none.y4m: cannot open: No such file or directory\n");
    EXPECT_EQ(run({EIGENTRACKD_PATH, "--set", "capture.fps=0"}, stem), 1);
    EXPECT_EQ(readText(stem + ".err"), "eigentrackd: --set capture.fps=0: 'capture.fps' = 0 is outside 0.1..1000\n");
    EXPECT_EQ(run({EIGENTRACKD_PATH, "--bogus"}, stem), 2);
}

}  // namespace
