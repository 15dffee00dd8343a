#include "eigentrack/host/plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "test_data.hpp"

namespace eigentrack {
namespace {

std::string errorOf(const std::string &png, const std::vector<host::PlotSeries> &series)
{
    try {
        host::plotLines(png, "t", "x", "y", series);
    } catch (const std::runtime_error &e) {
        return e.what();
    }
    return "no error";
}

TEST(Plot, WritesAPngWithShadedIntervals)
{
    if (host::findGnuplot().empty()) GTEST_SKIP() << "gnuplot is not installed";
    const std::string dir = test::makeTempDir("plot-test");
    const std::string png = dir + "/errors_it's.png";
    host::PlotSeries a{"MPJPE_mm", {0, 1, 2, 3}, {1, 3, std::nan(""), 2}};
    host::PlotSeries b{"angle 'deg'", {0, 3}, {0, 40}, true};
    host::plotLines(png, "title with_underscore", "time (s)", "error", {a, b}, {{0.5, 1.5}, {2.5, 3}}, "occluded");
    std::ifstream in(png, std::ios::binary);
    char signature[8] = {};
    in.read(signature, sizeof signature);
    EXPECT_EQ(std::string(signature, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    std::filesystem::remove_all(dir);
}

TEST(Plot, RejectsBadSeries)
{
    EXPECT_EQ(errorOf("/tmp/unused.png", {{"s", {0, 1}, {0}}}), "plot series 's' has 2 x values and 1 y values");
    EXPECT_EQ(errorOf("/tmp/unused.png", {{"s", {}, {}}}), "nothing to plot in /tmp/unused.png");
}

TEST(Plot, MissingGnuplotNamesThePackage)
{
    const char *saved = std::getenv("PATH");
    const std::string path = saved ? saved : "";
    setenv("PATH", "/nonexistent", 1);
    const std::string error = errorOf("/tmp/unused.png", {{"s", {0, 1}, {0, 1}}});
    setenv("PATH", path.c_str(), 1);
    EXPECT_EQ(error, "gnuplot is not installed (on Debian: apt-get install gnuplot-nox); cannot write /tmp/unused.png");
}

}  // namespace
}  // namespace eigentrack
