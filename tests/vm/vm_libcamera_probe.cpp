// Runs inside the test VM against vimc, libcamera's virtual camera
// (run-vm.sh): LibcameraSource through CameraManager, the pipeline handler
// and the IPA module. vimc offers RGB/BGR888 only, so the luma is
// computed into the source's own buffer.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "eigentrack/hal/libcamera_source.hpp"

using namespace eigentrack;
using namespace eigentrack::hal;

namespace {

SourceSettings settings()
{
    SourceSettings s;
    s.width = 320;
    s.height = 240;
    s.fps = 30;
    return s;
}

TEST(Vimc, OpensTheFirstCameraAndStreamsLuma)
{
    auto source = std::make_unique<LibcameraSource>("0");
    const Status opened = source->open(settings());
    ASSERT_TRUE(opened) << opened.message();
    std::printf("VM: libcamera: %s, %s %dx%d, in place: %d\n", source->name(), source->pixelFormatName(),
                source->width(), source->height(), source->inPlace());
    EXPECT_FALSE(source->inPlace());  // vimc has no YUV with a luma plane
    ASSERT_TRUE(source->start());
    std::uint32_t previous = 0;
    int gaps = 0, frames = 0, nonFlat = 0;
    std::int64_t firstNs = 0, lastNs = 0;
    for (int i = 0; i < 30; ++i) {
        Expected<Frame> frame = source->waitFrame(5000);
        ASSERT_TRUE(frame.isOk()) << frame.status().message();
        if (i > 0 && frame->sequence != previous + 1) ++gaps;
        previous = frame->sequence;
        int lo = 255, hi = 0;
        for (int y = 0; y < frame->height; y += 4)
            for (int x = 0; x < frame->width; x += 4) {
                const int v = frame->luma[y * frame->stride + x];
                lo = v < lo ? v : lo;
                hi = v > hi ? v : hi;
            }
        nonFlat += hi - lo > 32;  // vimc's test pattern has bars
        if (i == 0) firstNs = frame->timestampNs;
        lastNs = frame->timestampNs;
        ++frames;
        ASSERT_TRUE(source->release(*frame));
    }
    std::printf("VM: libcamera: %d frames in %.2f s, %d gaps, %lld dropped, %lld error frames\n", frames,
                (lastNs - firstNs) * 1e-9, gaps, source->stats().dropped, source->stats().errorFrames);
    EXPECT_EQ(frames, 30);
    EXPECT_EQ(gaps, 0);
    EXPECT_EQ(nonFlat, 30);
    ASSERT_TRUE(source->stop());
    // Again, after a restart.
    ASSERT_TRUE(source->start());
    Expected<Frame> again = source->waitFrame(5000);
    ASSERT_TRUE(again.isOk()) << again.status().message();
    ASSERT_TRUE(source->release(*again));
    source->close();
}

TEST(Vimc, AnUnknownCameraIsAnErrorNamingIt)
{
    auto source = std::make_unique<LibcameraSource>("7");
    const Status status = source->open(settings());
    EXPECT_EQ(status.code(), -ENODEV);
    std::printf("VM: %s\n", status.message());
}

}  // namespace
