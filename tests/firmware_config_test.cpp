// eigentrackd's configuration file and command-line overrides.
#include "eigentrack/firmware/config.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "test_data.hpp"

using namespace eigentrack;
using namespace eigentrack::firmware;

namespace {

std::string configFile(const std::string &tag, const std::string &text)
{
    return test::writeFile(test::makeTempDir(tag) + "/eigentrackd.json", text);
}

TEST(FirmwareConfig, ReadsEverySectionAndKeepsTheDefaultsOfAbsentKeys)
{
    const std::string path = configFile("cfg-ok", R"({
  "source": "v4l2:/dev/video2",
  "capture": {"width": 640, "height": 480, "fps": 25, "loop": true},
  "model": {"camera": "cam.json", "skeleton": "s.bvh", "shape": null, "basis": "b.etb", "completion": "paper"},
  "tracker": {"preset": "paper", "features": 400, "fixed": "LHipJoint", "band_pass": 0.5,
              "balance_weight": 2, "reacquire_interval": 0, "reacquire_period": 7},
  "output": {"bvh": "take.bvh", "vmc_port": 0, "stats_seconds": 2.5},
  "faults": {"reopen_max_ms": 2000},
  "run": {"max_frames": 12}
})");
    auto config = std::make_unique<DaemonConfig>();
    const Status status = loadConfigFile(path.c_str(), *config);
    ASSERT_TRUE(status) << status.message();
    EXPECT_STREQ(config->source, "v4l2:/dev/video2");
    EXPECT_EQ(config->capture.width, 640);
    EXPECT_EQ(config->capture.height, 480);
    EXPECT_DOUBLE_EQ(config->capture.fps, 25);
    EXPECT_TRUE(config->capture.loop);
    EXPECT_TRUE(config->capture.paced);  // default
    EXPECT_STREQ(config->model.camera, "cam.json");
    EXPECT_STREQ(config->model.shape, "");
    EXPECT_STREQ(config->model.basis, "b.etb");
    EXPECT_STREQ(config->model.completion, "paper");
    EXPECT_STREQ(config->tracker.preset, "paper");
    EXPECT_EQ(config->tracker.features, 400);
    EXPECT_DOUBLE_EQ(config->tracker.bandPass, 0.5);
    EXPECT_DOUBLE_EQ(config->tracker.balanceWeight, 2);
    EXPECT_EQ(config->tracker.reacquireInterval, 0);
    EXPECT_EQ(config->tracker.reacquirePeriod, 7);
    EXPECT_STREQ(config->output.bvh, "take.bvh");
    EXPECT_STREQ(config->output.json, "-");  // default
    EXPECT_EQ(config->output.vmcPort, 0);
    EXPECT_DOUBLE_EQ(config->output.statsSeconds, 2.5);
    EXPECT_EQ(config->faults.reopenMinMs, 100);
    EXPECT_EQ(config->faults.reopenMaxMs, 2000);
    EXPECT_EQ(config->maxFrames, 12);
    EXPECT_TRUE(checkConfig(*config));
}

TEST(FirmwareConfig, AnUnknownKeyIsNamedWithItsPlace)
{
    const std::string path = configFile("cfg-unknown", "{\n  \"capture\": {\n    \"widht\": 320\n  }\n}\n");
    auto config = std::make_unique<DaemonConfig>();
    const Status status = loadConfigFile(path.c_str(), *config);
    EXPECT_EQ(status.code(), -EINVAL);
    EXPECT_EQ(std::string(status.message()), path + ":3:5: unknown key 'capture.widht' (docs/firmware.md lists them)");
}

TEST(FirmwareConfig, WrongTypesAndRangesAreNamed)
{
    auto config = std::make_unique<DaemonConfig>();
    const std::string typePath = configFile("cfg-type", "{\"capture\": {\"fps\": \"30\"}}");
    EXPECT_EQ(std::string(loadConfigFile(typePath.c_str(), *config).message()),
              typePath + ":1:21: 'capture.fps' must be a number");
    const std::string rangePath = configFile("cfg-range", "{\"capture\": {\"width\": 1920}}");
    const Status range = loadConfigFile(rangePath.c_str(), *config);
    EXPECT_EQ(range.code(), -ERANGE);
    EXPECT_EQ(std::string(range.message()),
              rangePath + ":1:23: 'capture.width' = 1920 is outside 16..kMaxImageWidth = 640");
    const std::string intPath = configFile("cfg-int", "{\"output\": {\"vmc_port\": 39539.5}}");
    EXPECT_EQ(std::string(loadConfigFile(intPath.c_str(), *config).message()),
              intPath + ":1:25: 'output.vmc_port' must be an integer");
    const std::string sectionPath = configFile("cfg-section", "{\"output\": 3}");
    EXPECT_EQ(std::string(loadConfigFile(sectionPath.c_str(), *config).message()),
              sectionPath + ":1:12: 'output' must be an object (section 'output')");
}

TEST(FirmwareConfig, MalformedJsonIsTheReadersError)
{
    const std::string path = configFile("cfg-json", "{\"source\": \"file:a.y4m\",}");
    auto config = std::make_unique<DaemonConfig>();
    const Status status = loadConfigFile(path.c_str(), *config);
    EXPECT_FALSE(status.isOk());
    EXPECT_EQ(std::string(status.message()).rfind(path + ":1:", 0), 0u) << status.message();
}

TEST(FirmwareConfig, OverridesSetOneKeyEach)
{
    auto config = std::make_unique<DaemonConfig>();
    EXPECT_TRUE(applyOverride("source=file:clip.y4m", *config));
    EXPECT_TRUE(applyOverride("capture.paced=false", *config));
    EXPECT_TRUE(applyOverride("capture.fps=59.94", *config));
    EXPECT_TRUE(applyOverride("output.json=", *config));
    EXPECT_STREQ(config->source, "file:clip.y4m");
    EXPECT_FALSE(config->capture.paced);
    EXPECT_DOUBLE_EQ(config->capture.fps, 59.94);
    EXPECT_STREQ(config->output.json, "");
    EXPECT_STREQ(applyOverride("capture.paced=yes", *config).message(),
                 "--set capture.paced=yes: 'capture.paced' must be true or false");
    EXPECT_STREQ(applyOverride("capture.fps=fast", *config).message(),
                 "--set capture.fps=fast: 'capture.fps' must be a number");
    EXPECT_STREQ(applyOverride("capture.colour=grey", *config).message(),
                 "--set 'capture.colour=grey': unknown key 'capture.colour' (docs/firmware.md lists them)");
    EXPECT_STREQ(applyOverride("capture.fps", *config).message(), "--set 'capture.fps': expected key=value");
    EXPECT_EQ(applyOverride(("source=" + std::string(300, 'x')).c_str(), *config).code(), -ERANGE);
}

TEST(FirmwareConfig, TheSourceCameraAndSkeletonAreRequired)
{
    auto config = std::make_unique<DaemonConfig>();
    EXPECT_STREQ(checkConfig(*config).message(),
                 "configuration: 'source' is required (v4l2:/dev/video0, libcamera:0 or file:clip.y4m)");
    ASSERT_TRUE(applyOverride("source=file:a.y4m", *config));
    EXPECT_STREQ(checkConfig(*config).message(), "configuration: 'model.camera' is required (camera.json)");
    ASSERT_TRUE(applyOverride("model.camera=c.json", *config));
    EXPECT_STREQ(checkConfig(*config).message(), "configuration: 'model.skeleton' is required (a BVH file)");
}

TEST(FirmwareConfig, ThePrintedConfigurationReadsBackTheSame)
{
    auto config = std::make_unique<DaemonConfig>();
    ASSERT_TRUE(applyOverride("source=libcamera:1", *config));
    ASSERT_TRUE(applyOverride("output.stats_seconds=0.5", *config));
    static char text[16384];
    ASSERT_TRUE(formatConfig(*config, text, sizeof(text)));
    const std::string path = configFile("cfg-print", text);
    auto again = std::make_unique<DaemonConfig>();
    ASSERT_TRUE(loadConfigFile(path.c_str(), *again)) << text;
    static char text2[16384];
    ASSERT_TRUE(formatConfig(*again, text2, sizeof(text2)));
    EXPECT_STREQ(text, text2);
    EXPECT_NE(std::string(text).find("\"source\": \"libcamera:1\""), std::string::npos) << text;
}

// The example shipped with the install target is a valid configuration.
TEST(FirmwareConfig, TheInstalledExampleLoads)
{
    auto config = std::make_unique<DaemonConfig>();
    const std::string path = test::dataPath("../firmware/eigentrackd.json");
    const Status status = loadConfigFile(path.c_str(), *config);
    ASSERT_TRUE(status) << status.message();
    EXPECT_TRUE(checkConfig(*config));
    EXPECT_STREQ(config->source, "v4l2:/dev/video0");
}

// The configuration's share of tests/limits_test.cpp: every string and every
// capacity-bounded number is refused beyond its capacity, which the message
// names; at the capacity it is taken whole.
TEST(FirmwareConfig, LimitsNameTheirCapacity)
{
    auto config = std::make_unique<DaemonConfig>();
    auto expectLimit = [&](const std::string &tag, const std::string &text, const std::string &message) {
        const std::string path = configFile(tag, text);
        const Status status = loadConfigFile(path.c_str(), *config);
        EXPECT_EQ(status.code(), -ERANGE) << text;
        EXPECT_EQ(std::string(status.message()), path + message);
    };
    const std::string longest(kMaxConfigString - 1, 's');
    ASSERT_TRUE(loadConfigFile(configFile("lim-ok", "{\"source\": \"" + longest + "\"}").c_str(), *config));
    EXPECT_EQ(std::string(config->source), longest);
    expectLimit("lim-source", "{\"source\": \"" + longest + "s\"}",
                ":1:12: 'source' is 256 bytes, more than kMaxConfigString - 1 = 255");
    expectLimit("lim-host", "{\"output\": {\"vmc_host\": \"" + std::string(kMaxConfigHost, '1') + "\"}}",
                ":1:25: 'output.vmc_host' is 64 bytes, more than kMaxConfigHost - 1 = 63");
    expectLimit("lim-method", "{\"model\": {\"completion\": \"" + std::string(kMaxConfigMethod, 'm') + "\"}}",
                ":1:26: 'model.completion' is 32 bytes, more than kMaxConfigMethod - 1 = 31");
    expectLimit("lim-preset", "{\"tracker\": {\"preset\": \"" + std::string(kMaxConfigPreset, 'p') + "\"}}",
                ":1:24: 'tracker.preset' is 16 bytes, more than kMaxConfigPreset - 1 = 15");
    expectLimit("lim-features", "{\"tracker\": {\"features\": 1537}}",
                ":1:26: 'tracker.features' = 1537 is outside 0..kMaxFeaturePoints = 1536");
    expectLimit("lim-levels", "{\"tracker\": {\"levels\": 5}}",
                ":1:24: 'tracker.levels' = 5 is outside 0..kMaxPyramidLevels = 4");
    expectLimit("lim-band", "{\"tracker\": {\"band_pass\": 1.5}}",
                ":1:27: 'tracker.band_pass' = 1.5 is outside 0..1");
    expectLimit("lim-balance", "{\"tracker\": {\"balance_weight\": -2}}",
                ":1:32: 'tracker.balance_weight' = -2 is outside -1..1000");
    expectLimit("lim-reacquire", "{\"tracker\": {\"reacquire_interval\": 1001}}",
                ":1:36: 'tracker.reacquire_interval' = 1001 is outside -1..1000");
    expectLimit("lim-period", "{\"tracker\": {\"reacquire_period\": -2}}",
                ":1:34: 'tracker.reacquire_period' = -2 is outside -1..1000");
    expectLimit("lim-height", "{\"capture\": {\"height\": 481}}",
                ":1:24: 'capture.height' = 481 is outside 16..kMaxImageHeight = 480");
    expectLimit("lim-bytes", "{\"source\": \"" + std::string(kMaxJsonBytes, ' ') + "\"}",
                ": file is larger than kMaxJsonBytes = 65536 bytes");

    const Status set = applyOverride(("tracker.preset=" + std::string(kMaxConfigPreset, 'p')).c_str(), *config);
    EXPECT_EQ(set.code(), -ERANGE);
    EXPECT_STREQ(set.message(), "--set tracker.preset=pppppppppppppppp: 'tracker.preset' is 16 bytes, more than "
                                "kMaxConfigPreset - 1 = 15");
}

}  // namespace
