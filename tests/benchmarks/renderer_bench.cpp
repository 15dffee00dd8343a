// Rendering speed of a 320 × 240 frame of CMU 131_01 (27 capsules), with the
// automatic framing and with a larger person; the target is well under 50 ms.
#include <benchmark/benchmark.h>

#include "eigentrack/host/framing.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/renderer.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

void renderCmuFrame(benchmark::State &state)
{
    host::Motion motion = host::loadMotion(test::dataPath("cmu/131_01.bvh"));
    const BodyShape shape = defaultShape(motion.skeleton);
    host::FramingOptions framing;
    framing.personHeightPx = static_cast<double>(state.range(0));
    const Camera camera = host::frameCameraForMotion(shape, motion, 320, 240, framing);
    host::RenderOptions options;
    options.floorHeight = host::measureMotion(shape, motion).floorHeight;
    const host::Renderer renderer(motion.skeleton, shape, camera, options);
    Pose pose = Pose::rest(motion.skeleton);
    std::vector<std::uint8_t> luma;
    int frame = 0;
    for (auto _ : state) {
        poseFromChannels(motion.skeleton, motion.frames[frame].data(), pose);
        renderer.render(pose, frame, luma);
        benchmark::DoNotOptimize(luma.data());
        frame = (frame + 7) % motion.frameCount();
    }
}

}  // namespace

// 0: fit the whole clip; 120 and 220: person height in pixels.
BENCHMARK(renderCmuFrame)->Arg(0)->Arg(120)->Arg(220)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
