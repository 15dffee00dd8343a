// Source specs (v4l2:, libcamera:, file:) and the source built from one.
#include "eigentrack/hal/source_spec.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "eigentrack/hal/any_source.hpp"
#include "eigentrack/hal/timestamp_log.hpp"
#include "test_data.hpp"

using namespace eigentrack;
using namespace eigentrack::hal;

namespace {

TEST(HalSourceSpec, ParsesTheThreeSchemes)
{
    Expected<SourceSpec> v4l2 = parseSourceSpec("v4l2:/dev/video0");
    ASSERT_TRUE(v4l2.isOk());
    EXPECT_EQ(v4l2->kind, SourceKind::V4l2);
    EXPECT_STREQ(v4l2->target, "/dev/video0");
    Expected<SourceSpec> camera = parseSourceSpec("libcamera:1");
    ASSERT_TRUE(camera.isOk());
    EXPECT_EQ(camera->kind, SourceKind::Libcamera);
    EXPECT_STREQ(camera->target, "1");
    Expected<SourceSpec> file = parseSourceSpec("file:clips/a:b.y4m");
    ASSERT_TRUE(file.isOk());
    EXPECT_EQ(file->kind, SourceKind::File);
    EXPECT_STREQ(file->target, "clips/a:b.y4m");
}

TEST(HalSourceSpec, RefusesUnknownSchemesAndEmptyTargets)
{
    Expected<SourceSpec> unknown = parseSourceSpec("/dev/video0");
    EXPECT_STREQ(unknown.status().message(),
                 "source '/dev/video0': expected v4l2:/dev/videoN, libcamera:N or file:clip.y4m");
    Expected<SourceSpec> empty = parseSourceSpec("file:");
    EXPECT_STREQ(empty.status().message(), "source 'file:': nothing after 'file:'");
    const std::string longPath = "file:" + std::string(300, 'x');
    EXPECT_EQ(parseSourceSpec(longPath.c_str()).status().code(), -ERANGE);
}

TEST(HalAnySource, BuildsTheSourceTheSpecNames)
{
    const std::string dir = test::makeTempDir("anysource");
    const std::string path = test::writeFile(dir + "/one.y4m", "YUV4MPEG2 W2 H2 F30:1 Cmono\nFRAME\nabcd");
    auto any = std::make_unique<AnySource>();
    Expected<SourceSpec> spec = parseSourceSpec(("file:" + path).c_str());
    ASSERT_TRUE(spec.isOk());
    Y4mSourceOptions options;
    options.paced = false;
    ASSERT_TRUE(any->create(*spec, options));
    ASSERT_TRUE((*any)->open(SourceSettings()));
    ASSERT_TRUE((*any)->start());
    Expected<Frame> frame = (*any)->waitFrame(0);
    ASSERT_TRUE(frame.isOk());
    EXPECT_EQ(frame->luma[3], 'd');
    EXPECT_STREQ((*any)->name(), path.c_str());

    Expected<SourceSpec> v4l2 = parseSourceSpec("v4l2:/dev/video-none");
    ASSERT_TRUE(any->create(*v4l2, options));
    EXPECT_EQ((*any)->open(SourceSettings()).code(), -ENOENT);
}

TEST(HalTimestampLog, WritesOneLinePerFrame)
{
    const std::string dir = test::makeTempDir("tslog");
    TimestampLog log;
    ASSERT_TRUE(log.open((dir + "/clip.frames.csv").c_str()));
    ASSERT_TRUE(log.append(0, 1041, 81234567890123LL));
    ASSERT_TRUE(log.append(1, 1043, 81234634556789LL));
    ASSERT_TRUE(log.close());
    std::FILE *f = std::fopen((dir + "/clip.frames.csv").c_str(), "r");
    ASSERT_NE(f, nullptr);
    char text[256] = {};
    const std::size_t n = std::fread(text, 1, sizeof(text) - 1, f);
    std::fclose(f);
    EXPECT_EQ(std::string(text, n), "# eigentrack frames v1: frame,sequence,timestamp_ns (CLOCK_MONOTONIC)\n"
                                    "0,1041,81234567890123\n1,1043,81234634556789\n");
}

}  // namespace
