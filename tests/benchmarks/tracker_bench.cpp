// Per-frame tracking time on a rendered clip of CMU 131_01 (30 fps, default
// shape, automatic framing) at 320 × 240 and 640 × 480, with the default
// configuration, the paper's, and the default with re-acquisition tried on
// every frame (its worst case: the default tries it every fifth frame of a
// poor silhouette). Each iteration tracks the next frame; at
// the end of the clip the tracker is re-initialised at frame 0 (untimed).
// Counters: feature points, contour points and Gauss-Newton iterations per
// frame (the main solve's), re-acquisitions taken, and the bytes of tracker
// state.

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "eigentrack/gradient_tracker.hpp"
#include "rendered_clip.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

constexpr int kClipFrames = 60;

// Rendered once per size, before the first timed iteration.
const test::RenderedClip &clipAt(int width)
{
    static std::map<int, std::unique_ptr<test::RenderedClip>> clips;
    std::unique_ptr<test::RenderedClip> &clip = clips[width];
    if (!clip)
        clip = std::make_unique<test::RenderedClip>(
            test::renderClip(test::dataPath("cmu/131_01.bvh"), 30, kClipFrames, width, width * 3 / 4));
    return *clip;
}

GradientTracker gTracker;

bool start(benchmark::State &state, const test::RenderedClip &clip)
{
    const Status status = gTracker.initialize(clip.frame(0), clip.truth(0));
    if (!status.isOk()) state.SkipWithError(status.message());
    return status.isOk();
}

void trackFrame(benchmark::State &state)
{
    const test::RenderedClip &clip = clipAt(static_cast<int>(state.range(0)));
    TrackerConfig config = state.range(1) == 1 ? TrackerConfig::paper() : TrackerConfig();
    if (state.range(1) == 2) {
        config.reacquireInterval = 1;
        config.reacquireOverlap = 1.0f;
    }
    Expected<ParameterLayout> layout = ParameterLayout::create(clip.motion.skeleton);
    if (!layout.isOk()) {
        state.SkipWithError(layout.status().message());
        return;
    }
    const Status configured =
        gTracker.configure(clip.motion.skeleton, clip.shape, *layout, clip.camera, config, nullptr);
    if (!configured.isOk()) {
        state.SkipWithError(configured.message());
        return;
    }
    if (!start(state, clip)) return;

    long features = 0, contourPoints = 0, iterations = 0, lost = 0, reacquired = 0;
    int frame = 1;
    for (auto _ : state) {
        TrackResult result;
        const Status status = gTracker.track(clip.frame(frame), result);
        if (!status.isOk()) {
            state.SkipWithError(status.message());
            break;
        }
        features += result.features;
        contourPoints += result.contourPoints;
        iterations += result.iterations;
        lost += result.lost;
        reacquired += result.reacquired;
        if (++frame == clip.frameCount()) {
            state.PauseTiming();
            frame = 1;
            const bool restarted = start(state, clip);
            state.ResumeTiming();
            if (!restarted) break;
        }
    }
    state.counters["features"] = benchmark::Counter(static_cast<double>(features), benchmark::Counter::kAvgIterations);
    state.counters["contour"] =
        benchmark::Counter(static_cast<double>(contourPoints), benchmark::Counter::kAvgIterations);
    state.counters["iterations"] =
        benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
    state.counters["lost"] = benchmark::Counter(static_cast<double>(lost), benchmark::Counter::kAvgIterations);
    state.counters["reacquired"] =
        benchmark::Counter(static_cast<double>(reacquired), benchmark::Counter::kAvgIterations);
    state.counters["state_bytes"] = benchmark::Counter(static_cast<double>(GradientTracker::memoryBytes()),
                                                       benchmark::Counter::kDefaults, benchmark::Counter::kIs1024);
}

}  // namespace

// Arguments: image width (height = 3/4 of it); configuration: 0 = default,
// 1 = paper, 2 = default with re-acquisition tried on every frame.
BENCHMARK(trackFrame)
    ->ArgNames({"width", "config"})
    ->Args({320, 0})
    ->Args({320, 1})
    ->Args({320, 2})
    ->Args({640, 0})
    ->Args({640, 1})
    ->Args({640, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
