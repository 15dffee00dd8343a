// The tracker's whole state is one object of fixed size; at the compile-time
// capacity of 640 × 480 it must fit in 4 MiB (a Raspberry Pi class target
// keeps it in static storage next to the frame buffers). Prints the size of
// the object and of its large parts, so a change in a capacity shows up.

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "eigentrack/gradient_tracker.hpp"

namespace {

using namespace eigentrack;

constexpr std::size_t kMiB = 1024 * 1024;

void report(const char *name, std::size_t bytes)
{
    std::printf("  %-48s %9zu bytes  %7.3f MiB\n", name, bytes, static_cast<double>(bytes) / kMiB);
    ::testing::Test::RecordProperty(std::string("bytes_") + name, std::to_string(bytes));
}

TEST(TrackerMemory, FitsInFourMebibytesAtTheMaximumImageSize)
{
    static_assert(kMaxImageWidth == 640 && kMaxImageHeight == 480, "the budget below is for 640 x 480");
    EXPECT_EQ(GradientTracker::memoryBytes(), sizeof(GradientTracker));

    // The parts whose types are public; the rest is the per-sample and
    // per-feature arrays and the normal equations.
    const std::size_t mask = sizeof(ImageBuffer<std::uint8_t, kMaxImagePixels>);
    const std::size_t samples = kMaxSurfaceSamples * sizeof(SurfaceSample);
    const std::size_t listed = sizeof(Pyramid) + sizeof(BackgroundModel) + sizeof(ForegroundPyramid) + mask +
                               sizeof(BodyModel) + samples + 3 * sizeof(Pose) + sizeof(WorldPose) +
                               sizeof(JointLimits) + sizeof(Skeleton) + sizeof(BodyShape);
    ASSERT_LE(listed, sizeof(GradientTracker));

    std::printf("GradientTracker state at %d x %d:\n", kMaxImageWidth, kMaxImageHeight);
    report("GradientTracker", sizeof(GradientTracker));
    report("Pyramid", sizeof(Pyramid));
    report("BackgroundModel", sizeof(BackgroundModel));
    report("ForegroundPyramid", sizeof(ForegroundPyramid));
    report("ImageBuffer_mask", mask);
    report("SurfaceSample_x_kMaxSurfaceSamples", samples);
    report("BodyModel", sizeof(BodyModel));
    report("Pose_x3", 3 * sizeof(Pose));
    report("WorldPose", sizeof(WorldPose));
    report("JointLimits", sizeof(JointLimits));
    report("Skeleton", sizeof(Skeleton));
    report("BodyShape", sizeof(BodyShape));
    report("other_arrays_and_scratch", sizeof(GradientTracker) - listed);

    EXPECT_LE(GradientTracker::memoryBytes(), 4 * kMiB);
}

TEST(TrackerMemory, ImageBuffersAreSizedByTheCapacity)
{
    // Level 0 alone is kMaxImagePixels floats; the coarser levels add a third.
    EXPECT_GE(sizeof(Pyramid), kMaxImagePixels * sizeof(float));
    EXPECT_LE(sizeof(Pyramid), kMaxImagePixels * sizeof(float) * 4 / 3 + 64 * 1024);
    EXPECT_EQ(Pyramid::storageFloats(), pyramidStorageFloats());
    EXPECT_GE(sizeof(BackgroundModel), kMaxImagePixels * (sizeof(std::uint16_t) + 2));
    EXPECT_GE(sizeof(ForegroundPyramid), Pyramid::storageFloats());
}

}  // namespace
