// `eigentrack record`: frames from a source to Y4M plus the sidecar of
// sequence numbers and capture times.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "eigentrack/y4m.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

std::string readText(const std::string &path)
{
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// 4 frames of 8 x 4, frame f filled with 10·f + 1, at 30 fps.
std::string writeClip(const std::string &dir)
{
    std::string text = "YUV4MPEG2 W8 H4 F30:1 Ip C420jpeg\n";
    for (int f = 0; f < 4; ++f)
        text += "FRAME\n" + std::string(32, static_cast<char>(10 * f + 1)) + std::string(16, '\x80');
    return test::writeFile(dir + "/in.y4m", text);
}

int record(const std::string &arguments, const std::string &dir)
{
    // In a cross build, under the emulator.
    const std::string command = std::string(EIGENTRACK_TEST_EMULATOR " " EIGENTRACK_PATH) + " record " + arguments +
                                " >" + dir + "/out.txt 2>" + dir + "/err.txt";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(HalRecord, CopiesTheFramesAndWritesTheSidecar)
{
    const std::string dir = test::makeTempDir("record");
    const std::string in = writeClip(dir);
    ASSERT_EQ(record("--source file:" + in + " --unpaced --frames 3 --out " + dir + "/take.y4m", dir), 0)
        << readText(dir + "/err.txt");
    EXPECT_EQ(readText(dir + "/out.txt").rfind("recorded 3 frames (8 x 4, 30:1 fps) from " + in + ": 0 dropped, "
                                               "0 error frames, 0 timeouts; frames in " + dir + "/take.y4m, "
                                               "timestamps in " + dir + "/take.frames.csv\n", 0),
              0u)
        << readText(dir + "/out.txt");

    Y4mReader reader;
    ASSERT_TRUE(reader.open((dir + "/take.y4m").c_str()));
    EXPECT_EQ(reader.colour(), Y4mColour::Mono);
    EXPECT_EQ(reader.frameRateNum(), 30);
    EXPECT_EQ(reader.frameRateDen(), 1);
    EXPECT_EQ(reader.frameCount(), 3);
    ImageBuffer<std::uint8_t, 32> frame;
    for (int f = 0; f < 3; ++f) {
        ASSERT_TRUE(reader.readFrame(frame));
        EXPECT_EQ(frame.at(0, 0), 10 * f + 1);
        EXPECT_EQ(frame.at(7, 3), 10 * f + 1);
    }

    std::istringstream sidecar(readText(dir + "/take.frames.csv"));
    std::string line;
    std::getline(sidecar, line);
    EXPECT_EQ(line, "# eigentrack frames v1: frame,sequence,timestamp_ns (CLOCK_MONOTONIC)");
    long long previous = 0;
    for (int f = 0; f < 3; ++f) {
        ASSERT_TRUE(std::getline(sidecar, line));
        int frameIndex = -1;
        unsigned sequence = 0;
        long long timestamp = 0;
        ASSERT_EQ(std::sscanf(line.c_str(), "%d,%u,%lld", &frameIndex, &sequence, &timestamp), 3) << line;
        EXPECT_EQ(frameIndex, f);
        EXPECT_EQ(sequence, static_cast<unsigned>(f));
        EXPECT_GT(timestamp, previous);
        previous = timestamp;
    }
    EXPECT_FALSE(std::getline(sidecar, line));
}

TEST(HalRecord, StopsAtTheEndOfAFileAndNamesABadSource)
{
    const std::string dir = test::makeTempDir("record-end");
    const std::string in = writeClip(dir);
    ASSERT_EQ(record("--source file:" + in + " --unpaced --frames 100 --out " + dir + "/all.y4m --timestamps " + dir +
                         "/all.csv",
                     dir),
              0);
    EXPECT_EQ(readText(dir + "/out.txt").rfind("recorded 4 frames", 0), 0u);
    EXPECT_EQ(record("--source camera0 --out " + dir + "/x.y4m", dir), 1);
    EXPECT_EQ(readText(dir + "/err.txt"),
              "eigentrack record: source 'camera0': expected v4l2:/dev/videoN, libcamera:N or file:clip.y4m\n");
    EXPECT_EQ(record("--source v4l2:/dev/eigentrack-none --out " + dir + "/x.y4m", dir), 1);
    EXPECT_EQ(readText(dir + "/err.txt"),
              "eigentrack record: /dev/eigentrack-none: open failed: No such file or directory\n");
}

}  // namespace
