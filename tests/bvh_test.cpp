#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "eigentrack/bvh.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

struct Clip {
    std::unique_ptr<BvhReader> reader = std::make_unique<BvhReader>();
    std::vector<std::vector<double>> frames;
};

// Opens a file and reads all of its frames; returns "" or the first error.
std::string readAll(const std::string &path, Clip &clip)
{
    Status status = clip.reader->open(path.c_str());
    for (int f = 0; status && f < clip.reader->frameCount(); ++f) {
        std::vector<double> values(static_cast<std::size_t>(clip.reader->skeleton().channelCount()));
        status = clip.reader->readFrame(values.data());
        if (status) clip.frames.push_back(std::move(values));
    }
    return status ? std::string() : std::string(status.message());
}

// The same from text in memory, named "t.bvh" in messages.
std::string readText(const std::string &text, Clip &clip)
{
    Status status = clip.reader->openMemory(text.data(), text.size(), "t.bvh");
    for (int f = 0; status && f < clip.reader->frameCount(); ++f) {
        std::vector<double> values(static_cast<std::size_t>(clip.reader->skeleton().channelCount()));
        status = clip.reader->readFrame(values.data());
        if (status) clip.frames.push_back(std::move(values));
    }
    return status ? std::string() : std::string(status.message());
}

std::string errorOf(const std::string &text)
{
    Clip clip;
    return readText(text, clip);
}

// A small valid file: two joints, 9 channels, 2 frames (line numbers matter).
const char *const kSmall =
    "HIERARCHY\n"                                                                   // 1
    "ROOT Hips\n"                                                                   // 2
    "{\n"                                                                           // 3
    "\tOFFSET 0 0 0\n"                                                              // 4
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"   // 5
    "\tJOINT Chest\n"                                                               // 6
    "\t{\n"                                                                         // 7
    "\t\tOFFSET 0 10 0\n"                                                           // 8
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"                                // 9
    "\t\tEnd Site\n"                                                                // 10
    "\t\t{\n"                                                                       // 11
    "\t\t\tOFFSET 0 5 0\n"                                                          // 12
    "\t\t}\n"                                                                       // 13
    "\t}\n"                                                                         // 14
    "}\n"                                                                           // 15
    "MOTION\n"                                                                      // 16
    "Frames: 2\n"                                                                   // 17
    "Frame Time: 0.04\n"                                                            // 18
    "1 2 3 4 5 6 7 8 9\n"                                                           // 19
    "10 11 12 13 14 15 16 17 18\n";                                                 // 20

// kSmall with one exact piece of text replaced.
std::string smallWith(const std::string &from, const std::string &to)
{
    std::string text = kSmall;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from << " is not unique";
    return text.replace(at, from.size(), to);
}

void expectSameSkeleton(const Skeleton &a, const Skeleton &b)
{
    ASSERT_EQ(a.jointCount(), b.jointCount());
    ASSERT_EQ(a.channelCount(), b.channelCount());
    for (int j = 0; j < a.jointCount(); ++j) {
        const Joint &x = a.joint(j);
        const Joint &y = b.joint(j);
        EXPECT_STREQ(x.name, y.name);
        EXPECT_EQ(x.parent, y.parent) << x.name;
        EXPECT_EQ(x.offset, y.offset) << x.name;
        EXPECT_EQ(x.firstChannel, y.firstChannel) << x.name;
        ASSERT_EQ(x.channelCount, y.channelCount) << x.name;
        for (int c = 0; c < x.channelCount; ++c) EXPECT_EQ(x.channels[c], y.channels[c]) << x.name;
        EXPECT_EQ(x.hasEndSite, y.hasEndSite) << x.name;
        EXPECT_EQ(x.endSite, y.endSite) << x.name;
    }
}

std::string fileText(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

// --------------------------------------------------------------- bundled clips

TEST(BvhReader, ReadsCmuSkeletonAndFirstFrame)
{
    Clip clip;
    ASSERT_EQ(readAll(test::dataPath("cmu/131_01.bvh"), clip), "");
    const Skeleton &s = clip.reader->skeleton();
    EXPECT_EQ(s.jointCount(), 31);  // ROOT Hips and 30 JOINTs
    EXPECT_EQ(s.channelCount(), 6 + 30 * 3);
    EXPECT_EQ(clip.reader->frameCount(), 994);
    EXPECT_EQ(clip.frames.size(), 994u);
    EXPECT_DOUBLE_EQ(clip.reader->frameTime(), 0.0083333);

    EXPECT_STREQ(s.joint(0).name, "Hips");
    EXPECT_EQ(s.joint(0).parent, -1);
    EXPECT_STREQ(s.joint(2).name, "LeftHip");
    EXPECT_EQ(s.joint(2).parent, s.find("LHipJoint"));
    EXPECT_EQ(s.joint(2).offset, Eigen::Vector3d(1.24777, -1.64261, 0.71711));
    const Joint &toe = s.joint(s.find("LeftToe"));
    EXPECT_TRUE(toe.hasEndSite);
    EXPECT_EQ(toe.endSite, Eigen::Vector3d(0.0, 0.0, 1.13491));
    EXPECT_FALSE(s.joint(s.find("LeftKnee")).hasEndSite);

    // Mixed orders: Hips and legs Z-Y-X, arms Z-X-Y.
    const Channel hips[] = {Channel::Xposition, Channel::Yposition, Channel::Zposition,
                            Channel::Zrotation, Channel::Yrotation, Channel::Xrotation};
    ASSERT_EQ(s.joint(0).channelCount, 6);
    for (int c = 0; c < 6; ++c) EXPECT_EQ(s.joint(0).channels[c], hips[c]);
    const Joint &shoulder = s.joint(s.find("LeftShoulder"));
    ASSERT_EQ(shoulder.channelCount, 3);
    EXPECT_EQ(shoulder.channels[0], Channel::Zrotation);
    EXPECT_EQ(shoulder.channels[1], Channel::Xrotation);
    EXPECT_EQ(shoulder.channels[2], Channel::Yrotation);
    EXPECT_EQ(s.joint(1).firstChannel, 6);

    const double first[] = {5.2300, 16.9002, -33.8986, -5.4029, 9.8098, 10.4956, 0, 0, 0, -5.9433};
    for (int c = 0; c < 10; ++c) EXPECT_EQ(clip.frames[0][c], first[c]) << c;
    EXPECT_EQ(clip.frames[1][0], 5.2229);
}

TEST(BvhReader, ReadsBandaiSkeletonAndFirstFrame)
{
    Clip clip;
    ASSERT_EQ(readAll(test::dataPath("bandai/dataset-1_walk_normal_001.bvh"), clip), "");
    const Skeleton &s = clip.reader->skeleton();
    EXPECT_EQ(s.jointCount(), 22);
    EXPECT_EQ(s.channelCount(), 22 * 6);
    EXPECT_EQ(clip.reader->frameCount(), 195);  // "Frames:\t195"
    EXPECT_EQ(clip.frames.size(), 195u);
    EXPECT_DOUBLE_EQ(clip.reader->frameTime(), 0.0333333);

    const char *names[] = {"joint_Root", "Hips", "Spine", "Chest", "Neck", "Head", "Shoulder_L"};
    for (int j = 0; j < 7; ++j) EXPECT_STREQ(s.joint(j).name, names[j]);
    EXPECT_STREQ(s.joint(s.jointCount() - 1).name, "Toes_R");
    EXPECT_EQ(s.joint(s.find("Chest")).offset, Eigen::Vector3d(8.98455, -0.406207, 0.0));
    EXPECT_EQ(s.joint(s.find("Hips")).parent, 0);
    EXPECT_EQ(s.joint(s.find("UpperLeg_L")).parent, s.find("Hips"));
    for (int j = 0; j < s.jointCount(); ++j) {
        const Joint &joint = s.joint(j);
        ASSERT_EQ(joint.channelCount, 6) << joint.name;
        EXPECT_EQ(joint.channels[3], Channel::Zrotation);
        EXPECT_EQ(joint.channels[4], Channel::Xrotation);
        EXPECT_EQ(joint.channels[5], Channel::Yrotation);
    }

    const double first[] = {0, 0, 0, 0, 0, -0.0, -1.71443, 90.2704, -407.123, 86.4939, 1.64287, -1.13337,
                            15.7357, 5.1072e-06, -5.51764e-07};
    for (int c = 0; c < 15; ++c) EXPECT_EQ(clip.frames[0][c], first[c]) << c;
}

TEST(BvhReader, ReadFrameFailsOnceAllFramesAreRead)
{
    Clip clip;
    ASSERT_EQ(readText(kSmall, clip), "");
    double values[9];
    const Status status = clip.reader->readFrame(values);
    EXPECT_STREQ(status.message(), "t.bvh: all 2 frames have been read");
}

TEST(BvhReader, MissingFileNamesThePath)
{
    BvhReader reader;
    const Status status = reader.open("/nonexistent/walk.bvh");
    EXPECT_EQ(status.code(), -ENOENT);
    EXPECT_STREQ(status.message(), "/nonexistent/walk.bvh: cannot open: No such file or directory");
    EXPECT_FALSE(reader.isOpen());
}

// --------------------------------------------------------------- tolerance

TEST(BvhReader, ToleratesCrLfTabsBlanksAndNumberSpellings)
{
    const std::string text =
        "\xEF\xBB\xBFHIERARCHY\r\n"
        "ROOT   Hips {\r\n"
        "  OFFSET\t.5  -0   1e-05\r\n"
        "  CHANNELS 3 Xposition Yposition Zposition   \r\n"
        "  joint Left Up Leg\r"  // lone CR, lower-case keyword, 3ds Max style name
        "  {\r\n"
        "    OFFSET 1 2 3\r\n"
        "    CHANNELS 2 zrotation Xrotation\r\n"
        "    End Site { OFFSET 0 -1E+1 0 }\r\n"
        "  }\r\n"
        "  JOINT NoChannels\r\n"
        "  {\r\n"
        "    OFFSET 0 0 0\r\n"
        "    CHANNELS 0\r\n"
        "  }\r\n"
        "}\r\n"
        "MOTION\r\n"
        "Frames:\t2\r\n"
        "Frame Time:\t.0083333\r\n"
        "\r\n"
        ".5 -0 1e-05 +2 -3.\r\n"
        "\t 1   2 3 4 5  \r\n"
        "\r\n";
    Clip clip;
    ASSERT_EQ(readText(text, clip), "");
    const Skeleton &s = clip.reader->skeleton();
    ASSERT_EQ(s.jointCount(), 3);
    EXPECT_STREQ(s.joint(0).name, "Hips");
    EXPECT_EQ(s.joint(0).offset, Eigen::Vector3d(0.5, 0.0, 1e-5));
    EXPECT_STREQ(s.joint(1).name, "Left Up Leg");
    EXPECT_EQ(s.joint(1).channels[0], Channel::Zrotation);
    EXPECT_EQ(s.joint(1).endSite, Eigen::Vector3d(0, -10, 0));
    EXPECT_EQ(s.joint(2).channelCount, 0);
    EXPECT_EQ(s.joint(2).parent, 0);
    EXPECT_EQ(s.channelCount(), 5);
    EXPECT_DOUBLE_EQ(clip.reader->frameTime(), 0.0083333);
    ASSERT_EQ(clip.frames.size(), 2u);
    EXPECT_EQ(clip.frames[0], (std::vector<double>{0.5, -0.0, 1e-5, 2.0, -3.0}));
    EXPECT_EQ(clip.frames[1], (std::vector<double>{1, 2, 3, 4, 5}));
}

TEST(BvhReader, AcceptsALineOfExactlyMaxLength)
{
    std::string frame = "1 2 3 4 5 6 7 8 9";
    frame += std::string(kMaxLineLength - frame.size(), ' ');
    EXPECT_EQ(errorOf(smallWith("1 2 3 4 5 6 7 8 9\n", frame + "\n")), "");
}

// A chain ROOT J1 … J(n-1), each joint nested in the previous one.
std::string chain(int joints)
{
    std::string text = "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
    for (int j = 1; j < joints; ++j)
        text += "JOINT J" + std::to_string(j) + "\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
    text += "End Site\n{\nOFFSET 0 1 0\n}\n";
    for (int j = 0; j < joints; ++j) text += "}\n";
    return text + "MOTION\nFrames: 0\nFrame Time: 1\n";
}

TEST(BvhReader, AcceptsNestingAsDeepAsMaxJoints)
{
    Clip clip;
    ASSERT_EQ(readText(chain(kMaxJoints), clip), "");
    EXPECT_EQ(clip.reader->skeleton().jointCount(), kMaxJoints);
    EXPECT_EQ(clip.reader->skeleton().joint(kMaxJoints - 1).parent, kMaxJoints - 2);
    EXPECT_TRUE(clip.reader->skeleton().joint(kMaxJoints - 1).hasEndSite);
}

// --------------------------------------------------------------- malformed input

TEST(BvhReader, MissingBraceAfterJointName)
{
    EXPECT_EQ(errorOf(smallWith("\tJOINT Chest\n\t{\n", "\tJOINT Chest\n")),
              "t.bvh:7:3: expected '{' after JOINT name, got 'OFFSET'");
}

TEST(BvhReader, UnknownChannelName)
{
    EXPECT_EQ(errorOf(smallWith("CHANNELS 3 Zrotation Xrotation", "CHANNELS 3 Zrotation Wrotation")),
              "t.bvh:9:24: unknown channel 'Wrotation' (expected Xposition, Yposition, Zposition, Xrotation, "
              "Yrotation or Zrotation)");
}

TEST(BvhReader, MoreChannelsThanAJointHas)
{
    EXPECT_EQ(errorOf(smallWith("CHANNELS 6 Xposition", "CHANNELS 7 Xrotation Xposition")),
              "t.bvh:5:11: CHANNELS 7: a joint has at most kMaxChannelsPerJoint = 6 channels");
}

TEST(BvhReader, ChannelCountDiffersFromTheNamesListed)
{
    EXPECT_EQ(errorOf(smallWith("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Xrotation")),
              "t.bvh:9:12: CHANNELS 3 lists 2 channel names");
    EXPECT_EQ(errorOf(smallWith("CHANNELS 3 Zrotation", "CHANNELS 2 Zrotation")),
              "t.bvh:9:12: CHANNELS 2 lists 3 channel names");
    EXPECT_EQ(errorOf(smallWith("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Xrotation Zrotation")),
              "t.bvh:9:34: channel Zrotation listed twice");
    EXPECT_EQ(errorOf(smallWith("CHANNELS 3 Z", "CHANNELS -3 Z")),
              "t.bvh:9:12: expected a channel count after CHANNELS, got '-3'");
}

TEST(BvhReader, FrameWithOneValueTooFewOrTooMany)
{
    EXPECT_EQ(errorOf(smallWith("10 11 12 13 14 15 16 17 18", "10 11 12 13 14 15 16 17")),
              "t.bvh:20: frame 1 has 8 values, expected 9");
    EXPECT_EQ(errorOf(smallWith("10 11 12 13 14 15 16 17 18", "10 11 12 13 14 15 16 17 18 19")),
              "t.bvh:20: frame 1 has 10 values, expected 9");
}

TEST(BvhReader, NonNumericValue)
{
    EXPECT_EQ(errorOf(smallWith("1 2 3 4", "1 2 1.0x 4")), "t.bvh:19:5: frame 0: expected a number, got '1.0x'");
    EXPECT_EQ(errorOf(smallWith("1 2 3 4", "1 2 0x1p3 4")), "t.bvh:19:5: frame 0: expected a number, got '0x1p3'");
    EXPECT_EQ(errorOf(smallWith("1 2 3 4", "1 2 3e 4")), "t.bvh:19:5: frame 0: expected a number, got '3e'");
    EXPECT_EQ(errorOf(smallWith("1 2 3 4", "1 2 . 4")), "t.bvh:19:5: frame 0: expected a number, got '.'");
    EXPECT_EQ(errorOf(smallWith("OFFSET 0 10 0", "OFFSET 0 1O 0")),
              "t.bvh:8:12: expected a number after OFFSET, got '1O'");
    EXPECT_EQ(errorOf(smallWith("OFFSET 0 10 0", "OFFSET 0 10")),
              "t.bvh:9:3: expected a number after OFFSET, got 'CHANNELS'");
}

TEST(BvhReader, NonFiniteValues)
{
    EXPECT_EQ(errorOf(smallWith("1 2 3 4", "1 2 nan 4")), "t.bvh:19:5: frame 0: non-finite value 'nan'");
    EXPECT_EQ(errorOf(smallWith("1 2 3 4", "1 2 -inf 4")), "t.bvh:19:5: frame 0: non-finite value '-inf'");
    EXPECT_EQ(errorOf(smallWith("1 2 3 4", "1 2 1.#QNAN 4")), "t.bvh:19:5: frame 0: non-finite value '1.#QNAN'");
    EXPECT_EQ(errorOf(smallWith("1 2 3 4", "1 2 1e999 4")), "t.bvh:19:5: frame 0: value out of range '1e999'");
    EXPECT_EQ(errorOf(smallWith("OFFSET 0 10 0", "OFFSET 0 NaN 0")), "t.bvh:8:12: OFFSET: non-finite value 'NaN'");
    EXPECT_EQ(errorOf(smallWith("Frame Time: 0.04", "Frame Time: inf")),
              "t.bvh:18:13: Frame Time: non-finite value 'inf'");
    // Underflow is not garbage: the nearest double is zero.
    EXPECT_EQ(errorOf(smallWith("1 2 3 4", "1 2 1e-400 4")), "");
}

TEST(BvhReader, TruncatedFileNamesTheMissingFrame)
{
    EXPECT_EQ(errorOf(smallWith("Frames: 2", "Frames: 3")), "t.bvh:20: file ends after 2 of 3 frames (frame 2 is missing)");
    EXPECT_EQ(errorOf(smallWith("10 11 12 13 14 15 16 17 18\n", "")),
              "t.bvh:19: file ends after 1 of 2 frames (frame 1 is missing)");
    // Cut inside the hierarchy.
    const std::string text = kSmall;
    EXPECT_EQ(errorOf(text.substr(0, text.find("\t}\n}\n"))), "t.bvh:13:4: end of file inside joint 'Chest' (line 6), expected '}'");
}

TEST(BvhReader, LineLongerThanMaxLength)
{
    std::string frame = "1 2 3 4 5 6 7 8 9";
    frame += std::string(kMaxLineLength + 1 - frame.size(), ' ');
    EXPECT_EQ(errorOf(smallWith("1 2 3 4 5 6 7 8 9\n", frame + "\n")),
              "t.bvh:19:16385: line is longer than kMaxLineLength = 16384 bytes");
}

TEST(BvhReader, MoreThanMaxJointsJoints)
{
    // A root with kMaxJoints children: the last child is one too many.
    std::string text = "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n";
    for (int j = 1; j <= kMaxJoints; ++j)
        text += "JOINT J" + std::to_string(j) + "\n{\nOFFSET 0 0 1\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n";
    text += "}\nMOTION\nFrames: 0\nFrame Time: 1\n";
    const int lastJointLine = 5 + 5 * (kMaxJoints - 1) + 1;
    EXPECT_EQ(errorOf(text), "t.bvh:" + std::to_string(lastJointLine) + ":1: skeleton has more than kMaxJoints = 64 joints");
    // A chain one joint too deep: J64 follows J0's 5 lines and 63 joints of 4 lines.
    EXPECT_EQ(errorOf(chain(kMaxJoints + 1)), "t.bvh:" + std::to_string(5 + 4 * (kMaxJoints - 1) + 1) +
                                                  ":1: skeleton has more than kMaxJoints = 64 joints");
}

TEST(BvhReader, DuplicateJointName)
{
    EXPECT_EQ(errorOf(smallWith("JOINT Chest", "JOINT Hips")), "t.bvh:6:8: duplicate joint name 'Hips' (first declared on line 2)");
}

TEST(BvhReader, JointNameLongerThanCapacity)
{
    const std::string name(kMaxJointNameLength, 'n');
    EXPECT_EQ(errorOf(smallWith("JOINT Chest", "JOINT " + name)),
              "t.bvh:6:8: joint name 'nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn...' is longer than kMaxJointNameLength - 1 = 47 bytes");
}

TEST(BvhReader, EmptyFile)
{
    EXPECT_EQ(errorOf(""), "t.bvh:1:1: empty file, expected HIERARCHY");
}

TEST(BvhReader, MissingMotionSection)
{
    const std::string text = kSmall;
    EXPECT_EQ(errorOf(text.substr(0, text.find("MOTION"))), "t.bvh:15:2: missing MOTION section after the HIERARCHY");
    EXPECT_EQ(errorOf(smallWith("MOTION", "MOTIONS")), "t.bvh:16:1: expected MOTION, got 'MOTIONS'");
    EXPECT_EQ(errorOf(smallWith("Frames: 2", "Frames 2")), "t.bvh:17:1: expected 'Frames:' after MOTION, got 'Frames'");
    EXPECT_EQ(errorOf(smallWith("Frames: 2", "Frames: two")), "t.bvh:17:9: expected the frame count after 'Frames:', got 'two'");
    EXPECT_EQ(errorOf(smallWith("Frame Time: 0.04", "Frame Time: 0")), "t.bvh:18:13: Frame Time must be positive, got '0'");
}

TEST(BvhReader, OtherStructuralErrors)
{
    EXPECT_EQ(errorOf(smallWith("HIERARCHY\n", "")), "t.bvh:1:1: expected HIERARCHY, got 'ROOT'");
    EXPECT_EQ(errorOf(smallWith("ROOT Hips", "ROOT")), "t.bvh:2:5: expected a joint name after ROOT");
    EXPECT_EQ(errorOf(smallWith("\t\tEnd Site\n", "\t\tEnd\n")), "t.bvh:10:3: expected 'End Site'");
    EXPECT_EQ(errorOf(smallWith("\t\tOFFSET 0 10 0\n", "")), "t.bvh:9:3: expected OFFSET in joint 'Chest', got 'End'");
    EXPECT_EQ(errorOf(smallWith("\t\t}\n\t}", "\t\t}\n\t\tOFFSET 1 1 1\n\t}")),
              "t.bvh:14:3: expected JOINT, End Site or '}' in joint 'Chest', got 'OFFSET'");
    EXPECT_EQ(errorOf(smallWith("}\nMOTION", "}\nROOT Again\nMOTION")),
              "t.bvh:16:1: a second ROOT is not supported (one skeleton per file)");
    EXPECT_EQ(errorOf(smallWith("1 2 3", std::string("1 \0 3", 5))), "t.bvh:19:3: unexpected NUL byte");
    EXPECT_EQ(errorOf("HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 2000000000\nFrame Time: 1\n"),
              "t.bvh:7:1: the skeleton has no channels, so it cannot have MOTION");
}

TEST(BvhReader, AnErrorClosesTheReader)
{
    Clip clip;
    EXPECT_NE(readText(smallWith("10 11", "10 x"), clip), "");
    EXPECT_FALSE(clip.reader->isOpen());
    double values[9];
    EXPECT_STREQ(clip.reader->readFrame(values).message(), "no BVH file is open");
}

TEST(BvhReader, EveryTruncationAndByteFlipFailsWithALocation)
{
    const std::string text = kSmall;
    for (std::size_t n = 0; n < text.size(); ++n) {
        const std::string error = errorOf(text.substr(0, n));
        // Cutting the final newline or the last digit leaves a complete file.
        if (n + 2 >= text.size()) {
            EXPECT_EQ(error, "");
            continue;
        }
        ASSERT_EQ(error.rfind("t.bvh:", 0), 0u) << "cut at " << n << ": " << error;
    }
    std::srand(7);
    const char replacements[] = {'\0', '\n', '\r', ' ', '{', '}', '-', '.', 'e', 'x', '9', '\xff'};
    for (int trial = 0; trial < 2000; ++trial) {
        std::string mutated = text;
        mutated[std::rand() % mutated.size()] = replacements[std::rand() % sizeof(replacements)];
        const std::string error = errorOf(mutated);
        ASSERT_TRUE(error.empty() || error.rfind("t.bvh:", 0) == 0) << error;
    }
}

// --------------------------------------------------------------- writing

class BvhWriterTest : public ::testing::Test {
protected:
    std::string dir = test::makeTempDir("bvh");
};

void expectRoundTrip(const std::string &source, const std::string &copy)
{
    Clip original;
    ASSERT_EQ(readAll(source, original), "");
    {
        BvhWriter writer;
        ASSERT_TRUE(writer.open(copy.c_str(), original.reader->skeleton(), original.reader->frameTime()));
        for (const auto &frame : original.frames) ASSERT_TRUE(writer.writeFrame(frame.data()));
        ASSERT_TRUE(writer.close());
    }
    Clip reread;
    ASSERT_EQ(readAll(copy, reread), "");
    expectSameSkeleton(original.reader->skeleton(), reread.reader->skeleton());
    EXPECT_EQ(reread.reader->frameTime(), original.reader->frameTime());
    ASSERT_EQ(reread.reader->frameCount(), original.reader->frameCount());
    ASSERT_EQ(reread.frames.size(), original.frames.size());
    for (std::size_t f = 0; f < original.frames.size(); ++f)
        for (std::size_t c = 0; c < original.frames[f].size(); ++c)
            ASSERT_NEAR(reread.frames[f][c], original.frames[f][c], 1e-6) << "frame " << f << " channel " << c;
    // Shortest round-trip formatting makes the copy exact.
    EXPECT_EQ(reread.frames, original.frames);
}

TEST_F(BvhWriterTest, CmuRoundTrip)
{
    expectRoundTrip(test::dataPath("cmu/131_01.bvh"), dir + "/cmu.bvh");
}

TEST_F(BvhWriterTest, BandaiRoundTrip)
{
    expectRoundTrip(test::dataPath("bandai/dataset-1_walk_normal_001.bvh"), dir + "/bandai.bvh");
}

TEST_F(BvhWriterTest, WritesTabIndentedHierarchyLikeBlender)
{
    Clip clip;
    ASSERT_EQ(readText(kSmall, clip), "");
    const std::string path = dir + "/small.bvh";
    BvhWriter writer;
    ASSERT_TRUE(writer.open(path.c_str(), clip.reader->skeleton(), 0.04));
    const double frame[9] = {1.5, -0.0, 1e-5, 0.1, 2, 3, 4, 5, 123456789.125};
    ASSERT_TRUE(writer.writeFrame(frame));
    ASSERT_TRUE(writer.close());
    EXPECT_EQ(fileText(path),
              "HIERARCHY\n"
              "ROOT Hips\n"
              "{\n"
              "\tOFFSET 0 0 0\n"
              "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
              "\tJOINT Chest\n"
              "\t{\n"
              "\t\tOFFSET 0 10 0\n"
              "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
              "\t\tEnd Site\n"
              "\t\t{\n"
              "\t\t\tOFFSET 0 5 0\n"
              "\t\t}\n"
              "\t}\n"
              "}\n"
              "MOTION\n"
              "Frames: 1         \n"
              "Frame Time: 0.04\n"
              "1.5 0 1e-05 0.1 2 3 4 5 123456789.125\n");
}

TEST_F(BvhWriterTest, FlushLeavesAReadableFileWithTheFramesSoFar)
{
    Clip source;
    ASSERT_EQ(readAll(test::dataPath("bandai/dataset-1_walk_normal_001.bvh"), source), "");
    const std::string path = dir + "/partial.bvh";
    BvhWriter writer;
    ASSERT_TRUE(writer.open(path.c_str(), source.reader->skeleton(), source.reader->frameTime()));
    ASSERT_TRUE(writer.flush());
    {
        Clip partial;
        ASSERT_EQ(readAll(path, partial), "");
        EXPECT_EQ(partial.reader->frameCount(), 0);
    }
    for (int f = 0; f < 3; ++f) ASSERT_TRUE(writer.writeFrame(source.frames[f].data()));
    ASSERT_TRUE(writer.flush());
    const std::size_t sizeAfterThree = fileText(path).size();
    {
        Clip partial;
        ASSERT_EQ(readAll(path, partial), "");
        EXPECT_EQ(partial.reader->frameCount(), 3);
        ASSERT_EQ(partial.frames.size(), 3u);
        EXPECT_EQ(partial.frames[2], source.frames[2]);
    }
    for (int f = 3; f < 12; ++f) ASSERT_TRUE(writer.writeFrame(source.frames[f].data()));
    EXPECT_EQ(writer.framesWritten(), 12);
    ASSERT_TRUE(writer.close());
    Clip complete;
    ASSERT_EQ(readAll(path, complete), "");
    EXPECT_EQ(complete.reader->frameCount(), 12);
    EXPECT_GT(fileText(path).size(), sizeAfterThree);
    EXPECT_NE(fileText(path).find("\nFrames: 12        \n"), std::string::npos);
}

TEST_F(BvhWriterTest, RejectsNonFiniteValuesAndBadFrameTime)
{
    Clip clip;
    ASSERT_EQ(readText(kSmall, clip), "");
    const std::string path = dir + "/bad.bvh";
    BvhWriter writer;
    EXPECT_STREQ(writer.open(path.c_str(), clip.reader->skeleton(), 0.0).message(),
                 (path + ": frame time must be positive and finite, got 0").c_str());
    ASSERT_TRUE(writer.open(path.c_str(), clip.reader->skeleton(), 0.04));
    const double frame[9] = {1, 2, NAN, 4, 5, 6, 7, 8, 9};
    EXPECT_STREQ(writer.writeFrame(frame).message(), (path + ": frame 0, channel 2 is not finite").c_str());
    EXPECT_EQ(writer.framesWritten(), 0);
    ASSERT_TRUE(writer.close());
    Clip reread;
    EXPECT_EQ(readAll(path, reread), "");
}

TEST_F(BvhWriterTest, UnwritablePathNamesIt)
{
    Clip clip;
    ASSERT_EQ(readText(kSmall, clip), "");
    BvhWriter writer;
    const Status status = writer.open("/nonexistent/out.bvh", clip.reader->skeleton(), 0.04);
    EXPECT_STREQ(status.message(), "/nonexistent/out.bvh: cannot create: No such file or directory");
    EXPECT_FALSE(writer.isOpen());
}

}  // namespace
