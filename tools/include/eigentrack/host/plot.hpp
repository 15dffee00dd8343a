#pragma once
// Line plots written as PNG through gnuplot (Debian package gnuplot-nox): a
// data file and a script are written to a temporary folder and gnuplot is
// run on them. Errors throw std::runtime_error.

#include <string>
#include <vector>

namespace eigentrack::host {

struct PlotSeries {
    std::string name;  // legend entry
    std::vector<double> x;
    std::vector<double> y;  // NaN leaves a gap in the line
    bool rightAxis = false;  // against a second y axis on the right (another unit)
};

// A span of x drawn as a shaded band behind the lines (occlusion windows).
struct ShadedInterval {
    double begin = 0;
    double end = 0;
};

// The gnuplot executable found on PATH, or "" when it is not installed.
std::string findGnuplot();

// Throws when gnuplot is missing (naming the package), when a series has
// different numbers of x and y values, when there is nothing to plot or when
// gnuplot fails (then the script is kept and its path is in the message).
// The right axis, when a series uses it, is labelled with those series' names.
void plotLines(const std::string &pngPath, const std::string &title, const std::string &xLabel,
               const std::string &yLabel, const std::vector<PlotSeries> &series,
               const std::vector<ShadedInterval> &shaded = {}, const std::string &shadedLabel = "");

}  // namespace eigentrack::host
