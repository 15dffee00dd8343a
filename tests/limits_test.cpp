// Every compile-time capacity (capacity.hpp) that input can reach: the
// input at the capacity is read in full, one more is refused where it
// enters, with ERANGE and a message that names the capacity. Nothing is
// truncated. The firmware's configuration limits are in
// firmware_config_test.cpp (that test links the firmware).

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "eigentrack/basis_file.hpp"
#include "eigentrack/bvh.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/json.hpp"
#include "eigentrack/pose.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/y4m.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

// A chain of n joints J0 → J1 → …, each with `channels` channels.
std::string bvhChain(int n, const std::string &channels = "3 Zrotation Xrotation Yrotation")
{
    std::string text = "HIERARCHY\n";
    for (int j = 0; j < n; ++j)
        text += std::string(j == 0 ? "ROOT" : "JOINT") + " J" + std::to_string(j) + "\n{\nOFFSET 0 1 0\nCHANNELS " +
                channels + "\n";
    for (int j = 0; j < n; ++j) text += "}\n";
    return text + "MOTION\nFrames: 0\nFrame Time: 0.1\n";
}

std::string bvhOneJoint(const std::string &name, const std::string &channels = "1 Xposition")
{
    return "HIERARCHY\nROOT " + name + "\n{\nOFFSET 0 0 0\nCHANNELS " + channels +
           "\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n";
}

struct BvhResult {
    Status status;
    int joints = 0;
    int channels = 0;
};

BvhResult readBvh(const std::string &text, int frames = 0)
{
    auto reader = std::make_unique<BvhReader>();
    BvhResult result;
    result.status = reader->openMemory(text.data(), text.size(), "t.bvh");
    if (!result.status) return result;
    result.joints = reader->skeleton().jointCount();
    result.channels = reader->skeleton().channelCount();
    std::vector<double> values(static_cast<std::size_t>(result.channels));
    for (int f = 0; f < frames && result.status; ++f) result.status = reader->readFrame(values.data());
    return result;
}

Status parseJson(const std::string &text)
{
    auto document = std::make_unique<JsonDocument>();
    return document->parse(text.data(), text.size(), "t.json");
}

Status openY4m(const std::string &bytes)
{
    auto reader = std::make_unique<Y4mReader>();
    return reader->openMemory(reinterpret_cast<const std::uint8_t *>(bytes.data()), bytes.size(), "t.y4m");
}

std::string cameraJson(int width, int height)
{
    return "{\"width\": " + std::to_string(width) + ", \"height\": " + std::to_string(height) +
           ", \"fx\": 300, \"fy\": 300, \"cx\": 160, \"cy\": 120, "
           "\"world_to_camera\": {\"R\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], \"t\": [0, 0, 5]}}";
}

// A valid one-joint basis file, as bytes.
std::vector<std::uint8_t> tinyBasis(const std::string &dir)
{
    static const char *const names[] = {"J0"};
    const double references[4] = {1, 0, 0, 0};
    const double mean[3] = {0, 0, 0};
    const double eigenvalues[3] = {0.3, 0.2, 0.1};
    const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const BasisTables tables{3, 2, 1, names, references, mean, eigenvalues, identity, 30.0, identity, identity,
                             0.0, 10, 1, "limits_test"};
    auto basis = std::make_unique<EigenBasis>();
    EXPECT_TRUE(EigenBasis::fromTables(tables, *basis));
    const std::string path = dir + "/tiny.etb";
    EXPECT_TRUE(writeBasisFile(*basis, path.c_str()));
    std::ifstream in(path, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

void putU32(std::vector<std::uint8_t> &bytes, std::size_t at, std::uint32_t value)
{
    for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<std::uint8_t>(value >> (8 * i));
}

Status parseBasisBytes(const std::vector<std::uint8_t> &bytes)
{
    auto basis = std::make_unique<EigenBasis>();
    return parseBasis(bytes.data(), bytes.size(), "t.etb", *basis);
}

}  // namespace

// ---------------------------------------------------------------- BVH

TEST(Limits, BvhJointsAreLimitedByKMaxJoints)
{
    const BvhResult full = readBvh(bvhChain(kMaxJoints));
    ASSERT_TRUE(full.status) << full.status.message();
    EXPECT_EQ(full.joints, kMaxJoints);
    const BvhResult over = readBvh(bvhChain(kMaxJoints + 1));
    EXPECT_EQ(over.status.code(), -ERANGE);
    EXPECT_STREQ(over.status.message(), "t.bvh:258:1: skeleton has more than kMaxJoints = 64 joints");
}

TEST(Limits, BvhChannelsPerJointAreLimitedByKMaxChannelsPerJoint)
{
    const std::string six = "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";
    EXPECT_TRUE(readBvh(bvhOneJoint("Hips", six)).status);
    const BvhResult over = readBvh(bvhOneJoint("Hips", "7 Xposition Yposition Zposition Zrotation Xrotation "
                                                       "Yrotation Xrotation"));
    EXPECT_EQ(over.status.code(), -ERANGE);
    EXPECT_STREQ(over.status.message(),
                 "t.bvh:5:10: CHANNELS 7: a joint has at most kMaxChannelsPerJoint = 6 channels");
}

// kMaxChannels = kMaxJoints · kMaxChannelsPerJoint: a file reaches it only
// with both at their capacity, and then reads every channel of its frames.
TEST(Limits, BvhChannelsReachKMaxChannels)
{
    std::string text = bvhChain(kMaxJoints, "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation");
    text.replace(text.find("Frames: 0"), 9, "Frames: 1");
    for (int c = 0; c < kMaxChannels; ++c) text += c == 0 ? "0" : " 0";
    text += "\n";
    const BvhResult full = readBvh(text, 1);
    ASSERT_TRUE(full.status) << full.status.message();
    EXPECT_EQ(full.channels, kMaxChannels);
}

TEST(Limits, BvhJointNamesAreLimitedByKMaxJointNameLength)
{
    EXPECT_TRUE(readBvh(bvhOneJoint(std::string(kMaxJointNameLength - 1, 'a'))).status);
    const BvhResult over = readBvh(bvhOneJoint(std::string(kMaxJointNameLength, 'a')));
    EXPECT_EQ(over.status.code(), -ERANGE);
    EXPECT_STREQ(over.status.message(),
                 "t.bvh:2:6: joint name 'aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa...' is longer than kMaxJointNameLength - 1 "
                 "= 47 bytes");
}

TEST(Limits, BvhLinesAreLimitedByKMaxLineLength)
{
    // A frame line of exactly kMaxLineLength bytes: "0" and blanks.
    const std::string frame = "0" + std::string(kMaxLineLength - 1, ' ');
    EXPECT_TRUE(readBvh(bvhOneJoint("Hips") + frame + "\n", 1).status);
    const BvhResult over = readBvh(bvhOneJoint("Hips") + frame + " \n", 1);
    EXPECT_EQ(over.status.code(), -ERANGE);
    EXPECT_STREQ(over.status.message(), "t.bvh:10:16385: line is longer than kMaxLineLength = 16384 bytes");
}

// Messages are kMaxStatusMessage bytes: a long path keeps its end, where
// the file name is, and the message still says what is wrong.
TEST(Limits, LongPathsKeepTheirEndWithinKMaxStatusMessage)
{
    const std::string dir = test::makeTempDir("limits-path");
    std::string path = dir + "/" + std::string(200, 'd');
    ASSERT_EQ(std::system(("mkdir -p " + path).c_str()), 0);
    path += "/walk.bvh";
    test::writeFile(path, "HIERARCHY\nJOINT A\n");
    auto reader = std::make_unique<BvhReader>();
    const Status status = reader->open(path.c_str());
    const std::string message = status.message();
    EXPECT_EQ(message.rfind("...", 0), 0u) << message;
    EXPECT_NE(message.find("dddd/walk.bvh:2:1: expected ROOT, got 'JOINT'"), std::string::npos) << message;
    EXPECT_LT(message.size(), static_cast<std::size_t>(kMaxStatusMessage));
}

// ---------------------------------------------------------------- JSON

TEST(Limits, JsonTextIsLimitedByKMaxJsonBytes)
{
    const std::string full = "\"" + std::string(kMaxJsonBytes - 2, 'x') + "\"";
    EXPECT_TRUE(parseJson(full));
    const Status over = parseJson(full + " ");
    EXPECT_EQ(over.code(), -ERANGE);
    EXPECT_STREQ(over.message(), "t.json: text is larger than kMaxJsonBytes = 65536 bytes");

    const std::string path = test::writeFile(test::makeTempDir("limits-json") + "/big.json", full + " ");
    auto document = std::make_unique<JsonDocument>();
    const Status file = document->loadFile(path.c_str());
    EXPECT_EQ(file.code(), -ERANGE);
    EXPECT_EQ(std::string(file.message()), path + ": file is larger than kMaxJsonBytes = 65536 bytes");
}

TEST(Limits, JsonValuesAreLimitedByKMaxJsonTokens)
{
    auto array = [](int elements) {
        std::string text = "[";
        for (int i = 0; i < elements; ++i) text += i == 0 ? "0" : ",0";
        return text + "]";
    };
    EXPECT_TRUE(parseJson(array(kMaxJsonTokens - 1)));  // the array is a token too
    const Status over = parseJson(array(kMaxJsonTokens));
    EXPECT_EQ(over.code(), -ERANGE);
    EXPECT_STREQ(over.message(), "t.json:1:4096: more than kMaxJsonTokens = 2048 values and keys");
}

TEST(Limits, JsonNestingIsLimitedByKMaxJsonDepth)
{
    auto nested = [](int depth) { return std::string(depth, '[') + std::string(depth, ']'); };
    EXPECT_TRUE(parseJson(nested(kMaxJsonDepth)));
    const Status over = parseJson(nested(kMaxJsonDepth + 1));
    EXPECT_EQ(over.code(), -ERANGE);
    EXPECT_STREQ(over.message(), "t.json:1:33: arrays and objects nested deeper than kMaxJsonDepth = 32");
}

// ---------------------------------------------------------------- Y4M

TEST(Limits, Y4mFramesAreLimitedByKMaxImageWidthAndHeight)
{
    const std::string full = "YUV4MPEG2 W640 H480 Cmono\nFRAME\n" + std::string(kMaxImagePixels, '\x80');
    auto reader = std::make_unique<Y4mReader>();
    ASSERT_TRUE(reader->openMemory(reinterpret_cast<const std::uint8_t *>(full.data()), full.size(), "t.y4m"));
    auto luma = std::make_unique<ImageBuffer<std::uint8_t, kMaxImagePixels>>();
    EXPECT_TRUE(reader->readFrame(*luma));

    const Status wide = openY4m("YUV4MPEG2 W641 H480\n");
    EXPECT_EQ(wide.code(), -ERANGE);
    EXPECT_STREQ(wide.message(), "t.y4m: width 641 (byte 10) exceeds kMaxImageWidth = 640");
    const Status tall = openY4m("YUV4MPEG2 W640 H481\n");
    EXPECT_EQ(tall.code(), -ERANGE);
    EXPECT_STREQ(tall.message(), "t.y4m: height 481 (byte 15) exceeds kMaxImageHeight = 480");
    // More digits than an int holds is beyond the capacity too, not a malformed tag.
    const Status huge = openY4m("YUV4MPEG2 W640 H4294967297\n");
    EXPECT_EQ(huge.code(), -ERANGE);
    EXPECT_STREQ(huge.message(), "t.y4m: height 4294967297 (byte 15) exceeds kMaxImageHeight = 480");
}

TEST(Limits, Y4mHeaderLinesAreLimitedByKMaxLineLength)
{
    const Status header = openY4m("YUV4MPEG2 W4 H2 X" + std::string(kMaxLineLength, 'x') + "\n");
    EXPECT_EQ(header.code(), -ERANGE);
    EXPECT_STREQ(header.message(), "t.y4m: stream header has no end of line within kMaxLineLength = 16384 bytes");

    const std::string frame = "YUV4MPEG2 W4 H2 Cmono\nFRAME X" + std::string(kMaxLineLength, 'x') + "\n12345678";
    auto reader = std::make_unique<Y4mReader>();
    ASSERT_TRUE(reader->openMemory(reinterpret_cast<const std::uint8_t *>(frame.data()), frame.size(), "t.y4m"));
    auto luma = std::make_unique<ImageBuffer<std::uint8_t, 8>>();
    const Status status = reader->readFrame(*luma);
    EXPECT_EQ(status.code(), -ERANGE);
    EXPECT_STREQ(status.message(),
                 "t.y4m: frame 0 header at byte 22 has no end of line within kMaxLineLength = 16384 bytes");
}

TEST(Limits, Y4mTagsAreLimitedByKMaxY4mTagLength)
{
    const std::string colour(kMaxY4mTagLength - 1, '4');  // with its 'C': kMaxY4mTagLength bytes
    EXPECT_EQ(openY4m("YUV4MPEG2 W4 H2 C" + colour + "\n").code(), -ENOTSUP);  // read, but no colour space
    const Status over = openY4m("YUV4MPEG2 W4 H2 C" + colour + "4\n");
    EXPECT_EQ(over.code(), -ERANGE);
    EXPECT_STREQ(over.message(), "t.y4m: header tag at byte 16 is longer than kMaxY4mTagLength = 64 bytes");
}

// ---------------------------------------------------------------- camera.json, shape.json

TEST(Limits, CameraSizeIsLimitedByKMaxImageWidthAndHeight)
{
    const std::string dir = test::makeTempDir("limits-camera");
    EXPECT_TRUE(loadCamera(test::writeFile(dir + "/full.json", cameraJson(640, 480)).c_str()));
    const std::string wide = test::writeFile(dir + "/wide.json", cameraJson(641, 480));
    const Expected<Camera> w = loadCamera(wide.c_str());
    EXPECT_EQ(w.status().code(), -ERANGE);
    EXPECT_EQ(std::string(w.status().message()), wide + ":1:11: 'width' = 641 is outside 1..kMaxImageWidth = 640");
    const std::string tall = test::writeFile(dir + "/tall.json", cameraJson(640, 481));
    const Expected<Camera> t = loadCamera(tall.c_str());
    EXPECT_EQ(t.status().code(), -ERANGE);
    EXPECT_EQ(std::string(t.status().message()),
              tall + ":1:26: 'height' = 481 is outside 1..kMaxImageHeight = 480");
}

TEST(Limits, ShapeSegmentsAreLimitedByKMaxCapsules)
{
    auto reader = std::make_unique<BvhReader>();
    const std::string text = bvhChain(2);
    ASSERT_TRUE(reader->openMemory(text.data(), text.size(), "t.bvh"));
    auto segments = [](int n) {
        std::string json = "{\"units\": \"cm\", \"segments\": [";
        for (int i = 0; i < n; ++i) json += std::string(i ? ", " : "") + "{\"joint\": \"J0\", \"to\": \"J1\", \"radius\": 1}";
        return json + "]}";
    };
    const std::string dir = test::makeTempDir("limits-shape");
    const Expected<BodyShape> full =
        loadShape(test::writeFile(dir + "/full.json", segments(kMaxCapsules)).c_str(), reader->skeleton());
    ASSERT_TRUE(full) << full.status().message();
    EXPECT_EQ(full->count, kMaxCapsules);
    const std::string path = test::writeFile(dir + "/over.json", segments(kMaxCapsules + 1));
    const Expected<BodyShape> over = loadShape(path.c_str(), reader->skeleton());
    EXPECT_EQ(over.status().code(), -ERANGE);
    EXPECT_EQ(std::string(over.status().message()),
              path + ":1:29: 'segments' has 49 segments, more than kMaxCapsules = 48");
}

TEST(Limits, ShapeJointNamesAreLimitedByKMaxJointNameLength)
{
    auto reader = std::make_unique<BvhReader>();
    const std::string text = bvhChain(2);
    ASSERT_TRUE(reader->openMemory(text.data(), text.size(), "t.bvh"));
    const std::string dir = test::makeTempDir("limits-shape-name");
    const std::string path = test::writeFile(
        dir + "/long.json", "{\"segments\": [{\"joint\": \"" + std::string(kMaxJointNameLength, 'j') +
                                "\", \"to\": [0, 1, 0], \"radius\": 1}]}");
    const Expected<BodyShape> shape = loadShape(path.c_str(), reader->skeleton());
    EXPECT_EQ(std::string(shape.status().message()),
              path + ":1:25: 'segments[0].joint' is no joint of the skeleton (longer than kMaxJointNameLength - 1 = "
                     "47 bytes)");
}

// The default capsules of a skeleton with more bones than kMaxCapsules.
TEST(Limits, DefaultShapeIsLimitedByKMaxCapsules)
{
    auto reader = std::make_unique<BvhReader>();
    const std::string text = bvhChain(kMaxJoints);
    ASSERT_TRUE(reader->openMemory(text.data(), text.size(), "t.bvh"));
    auto shape = std::make_unique<BodyShape>();
    const Status status = defaultShape(reader->skeleton(), *shape);
    EXPECT_EQ(status.code(), -ERANGE);
    EXPECT_STREQ(status.message(),
                 "the default shape of this skeleton needs 64 capsules, more than kMaxCapsules = 48");
}

// ---------------------------------------------------------------- pose, basis

TEST(Limits, FreeJointsAreLimitedByKMaxPoseParams)
{
    auto reader = std::make_unique<BvhReader>();
    const std::string text = bvhChain(kMaxJoints);
    ASSERT_TRUE(reader->openMemory(text.data(), text.size(), "t.bvh"));
    const Expected<ParameterLayout> layout = ParameterLayout::create(reader->skeleton());
    EXPECT_EQ(layout.status().code(), -ERANGE);
    EXPECT_STREQ(layout.status().message(), "64 free joints need 192 pose parameters (kMaxPoseParams = 96)");
}

TEST(Limits, BasisFilesAreLimitedByKMaxPostureParams)
{
    std::vector<std::uint8_t> bytes = tinyBasis(test::makeTempDir("limits-basis-m"));
    ASSERT_TRUE(parseBasisBytes(bytes));
    putU32(bytes, 20, kMaxPostureParams + 3);
    const Status status = parseBasisBytes(bytes);
    EXPECT_EQ(status.code(), -ERANGE);
    EXPECT_STREQ(status.message(), "t.etb: byte 20: m = 93 (a multiple of 3, at most kMaxPostureParams = 90)");
}

TEST(Limits, BasisJointNamesAreLimitedByKMaxJointNameLength)
{
    std::vector<std::uint8_t> bytes = tinyBasis(test::makeTempDir("limits-basis-name"));
    bytes[36] = kMaxJointNameLength;  // the first joint's name length
    const Status status = parseBasisBytes(bytes);
    EXPECT_EQ(status.code(), -ERANGE);
    EXPECT_STREQ(status.message(),
                 "t.etb: byte 36: joint 0: name of 48 bytes (at most kMaxJointNameLength - 1 = 47)");
}

TEST(Limits, BasisProvenanceIsLimitedByKMaxBasisProvenance)
{
    std::vector<std::uint8_t> bytes = tinyBasis(test::makeTempDir("limits-basis-text"));
    const std::size_t lengthAt = bytes.size() - 4 - std::strlen("limits_test") - 4;
    putU32(bytes, lengthAt, kMaxBasisProvenance);
    const Status status = parseBasisBytes(bytes);
    EXPECT_EQ(status.code(), -ERANGE);
    EXPECT_EQ(std::string(status.message()), "t.etb: byte " + std::to_string(lengthAt) +
                                                 ": provenance of 1024 bytes (at most kMaxBasisProvenance - 1 = 1023)");
}
