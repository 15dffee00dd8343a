// eigentrackd's running loop allocates nothing: 1000 frames of
// Daemon::step() (capture from a looping file source, track, complete,
// emit JSON lines, BVH frames with periodic flushes, VMC bundles over UDP,
// periodic stats) with every allocation function counting.
//
// The counting replacements are tests/support/allocation_counter.cpp;
// allocation_test.cpp holds the self-checks that prove they catch every path.

#include <execinfo.h>
#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <sstream>
#include <string>

#include "eigentrack/bvh.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/firmware/daemon.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/y4m.hpp"
#include "firmware_vmc_receiver.hpp"
#include "allocation_counter.hpp"
#include "rendered_clip.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;
using test::AllocationCounts;
using test::CountingWindow;
using test::firstAllocation;


// Static, as on the device.
firmware::Daemon gDaemon;

// The first 30 frames of CMU 131_01 at 160 x 120 as a sequence on disk.
std::string writeSequence()
{
    const std::string dir = test::makeTempDir("fw-alloc");
    const test::RenderedClip clip = test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, 30, 160, 120);
    Y4mWriter video;
    EXPECT_TRUE(video.open((dir + "/video.y4m").c_str(), 160, 120, 30, 1, Y4mColour::Mono));
    for (int f = 0; f < clip.frameCount(); ++f) EXPECT_TRUE(video.writeFrame(clip.frame(f)));
    EXPECT_TRUE(video.close());
    EXPECT_TRUE(saveCamera((dir + "/camera.json").c_str(), clip.camera));
    EXPECT_TRUE(saveShape((dir + "/shape.json").c_str(), clip.motion.skeleton, clip.shape));
    BvhWriter truth;
    EXPECT_TRUE(truth.open((dir + "/truth.bvh").c_str(), clip.motion.skeleton, 1.0 / 30));
    EXPECT_TRUE(truth.writeFrame(clip.motion.frames[0].data()));
    EXPECT_TRUE(truth.close());
    return dir;
}

TEST(FirmwareAllocation, TheRunningLoopAllocatesNothingOver1000Frames)
{
    const std::string dir = writeSequence();
    test::VmcReceiver receiver;
    auto config = std::make_unique<firmware::DaemonConfig>();
    for (const std::string &set :
         {"source=file:" + dir + "/video.y4m", std::string("capture.paced=false"), std::string("capture.loop=true"),
          "model.camera=" + dir + "/camera.json", "model.skeleton=" + dir + "/truth.bvh",
          "model.shape=" + dir + "/shape.json", "output.json=" + dir + "/run.jsonl", "output.bvh=" + dir + "/run.bvh",
          std::string("output.bvh_flush_frames=10"),
          // Fewer points than the default: the same code paths, and 1000
          // frames stay quick under the cross build's emulator too.
          std::string("tracker.features=150"), "output.vmc_port=" + std::to_string(receiver.port()),
          std::string("output.stats_seconds=0.2")})
        ASSERT_TRUE(firmware::applyOverride(set.c_str(), *config)) << set;
    const Status ready = gDaemon.setUp(*config);
    ASSERT_TRUE(ready) << ready.message();
    // Warm-up outside the window: the first frame initialises the tracker,
    // the first writes give the streams their buffers.
    for (int i = 0; i < 40; ++i) ASSERT_TRUE(gDaemon.step());

    Status failed;
    CountingWindow window;
    for (int i = 0; i < 1000 && failed.isOk(); ++i) failed = gDaemon.step();
    const AllocationCounts counts = window.stop();
    ASSERT_TRUE(failed) << failed.message();
    const long long packets = gDaemon.vmc().stats().packets;
    ASSERT_TRUE(gDaemon.shutDown("test done"));

    const firmware::DaemonStats &stats = gDaemon.stats();
    EXPECT_EQ(stats.frames, 1040);
    EXPECT_EQ(stats.skipped, 0);
    EXPECT_EQ(packets, 1040);
    EXPECT_EQ(counts.news, 0) << firstAllocation();
    EXPECT_EQ(counts.mallocs, 0) << firstAllocation();
    std::printf("1000 frames of the loop: %ld operator new, %ld malloc-family calls; %lld VMC packets, "
                "%lld divergences, %lld lost\n",
                counts.news, counts.mallocs, packets, stats.divergences, stats.lostFrames);
}

}  // namespace
