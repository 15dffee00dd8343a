#include "eigentrack/host/plot.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char **environ;

namespace eigentrack::host {

namespace {

namespace fs = std::filesystem;

const char kShadeColour[] = "#f4b6b6";

// gnuplot's single-quoted strings take no escapes but '' for a quote.
std::string gnuplotString(const std::string &text)
{
    std::string quoted = "'";
    for (char c : text) quoted += c == '\'' ? std::string("''") : std::string(1, c);
    return quoted + "'";
}

fs::path makeWorkDir()
{
    std::string pattern = (fs::temp_directory_path() / "eigentrack-plot-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
        throw std::runtime_error("cannot create a temporary folder for gnuplot: " + std::string(std::strerror(errno)));
    return pattern;
}

void writeData(const fs::path &path, const std::vector<PlotSeries> &series)
{
    std::ofstream out(path);
    char number[64];
    // Two blank lines separate gnuplot data blocks, addressed by `index`.
    for (const PlotSeries &s : series) {
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            std::snprintf(number, sizeof number, "%.17g %.17g\n", s.x[i], s.y[i]);
            out << number;
        }
        out << "\n\n";
    }
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

void writeScript(const fs::path &path, const fs::path &dataPath, const std::string &pngPath, const std::string &title,
                 const std::string &xLabel, const std::string &yLabel, const std::vector<PlotSeries> &series,
                 const std::vector<ShadedInterval> &shaded, const std::string &shadedLabel)
{
    std::ofstream out(path);
    // pngcairo draws anti-aliased lines; plain png (libgd) is the fallback of
    // builds without cairo.
    out << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 1200,600 font 'sans,10' }"
           " else { set terminal png size 1200,600 }\n"
        << "set termoption noenhanced\n"  // joint names contain underscores
        << "set output " << gnuplotString(pngPath) << "\n"
        << "set title " << gnuplotString(title) << "\n"
        << "set xlabel " << gnuplotString(xLabel) << "\n"
        << "set ylabel " << gnuplotString(yLabel) << "\n"
        << "set grid\n"
        << "set key below\n";
    std::string rightLabel;
    for (const PlotSeries &s : series)
        if (s.rightAxis && !s.x.empty()) rightLabel += (rightLabel.empty() ? "" : ", ") + s.name;
    if (!rightLabel.empty())
        out << "set ytics nomirror\nset y2tics\nset y2label " << gnuplotString(rightLabel) << "\n";
    int object = 1;
    for (const ShadedInterval &s : shaded)
        out << "set object " << object++ << " rectangle from first " << s.begin << ", graph 0 to first " << s.end
            << ", graph 1 behind fillcolor rgb '" << kShadeColour << "' fillstyle solid 0.5 noborder\n";
    out << "plot ";
    const char *separator = "";
    for (std::size_t i = 0; i < series.size(); ++i) {
        if (series[i].x.empty()) continue;
        out << separator << gnuplotString(dataPath.string()) << " index " << i
            << " using 1:2" << (series[i].rightAxis ? " axes x1y2" : "") << " with lines linewidth 1.5 title "
            << gnuplotString(series[i].name);
        separator = ", ";
    }
    if (!shaded.empty() && !shadedLabel.empty())
        out << ", keyentry with boxes fillcolor rgb '" << kShadeColour << "' fillstyle solid 0.5 noborder title "
            << gnuplotString(shadedLabel);
    out << "\n";
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Runs gnuplot without a shell; its messages go to errorPath. Returns the
// exit status, or -1 when it could not be started.
int runGnuplot(const std::string &gnuplot, const fs::path &script, const fs::path &errorPath)
{
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, errorPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::string scriptPath = script.string();
    char *argv[] = {const_cast<char *>(gnuplot.c_str()), scriptPath.data(), nullptr};
    pid_t pid = 0;
    const int spawned = posix_spawn(&pid, gnuplot.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) return -1;
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string firstLines(const fs::path &path, int count)
{
    std::ifstream in(path);
    std::string line, text;
    for (int i = 0; i < count && std::getline(in, line);) {
        if (line.find_first_not_of(" \t^") == std::string::npos) continue;
        text += (text.empty() ? "" : " / ") + line;
        ++i;
    }
    return text;
}

}  // namespace

std::string findGnuplot()
{
    const char *path = std::getenv("PATH");
    std::stringstream folders(path ? path : "");
    std::string folder;
    while (std::getline(folders, folder, ':')) {
        if (folder.empty()) continue;
        const fs::path candidate = fs::path(folder) / "gnuplot";
        std::error_code ec;
        if (fs::is_regular_file(candidate, ec) && access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
    return "";
}

void plotLines(const std::string &pngPath, const std::string &title, const std::string &xLabel,
               const std::string &yLabel, const std::vector<PlotSeries> &series,
               const std::vector<ShadedInterval> &shaded, const std::string &shadedLabel)
{
    bool anyPoint = false;
    for (const PlotSeries &s : series) {
        if (s.x.size() != s.y.size())
            throw std::runtime_error("plot series '" + s.name + "' has " + std::to_string(s.x.size()) +
                                     " x values and " + std::to_string(s.y.size()) + " y values");
        anyPoint = anyPoint || !s.x.empty();
    }
    if (!anyPoint) throw std::runtime_error("nothing to plot in " + pngPath);
    const std::string gnuplot = findGnuplot();
    if (gnuplot.empty())
        throw std::runtime_error("gnuplot is not installed (on Debian: apt-get install gnuplot-nox); cannot write " +
                                 pngPath);

    const fs::path dir = makeWorkDir();
    const fs::path data = dir / "plot.dat", script = dir / "plot.gp", errors = dir / "gnuplot.log";
    writeData(data, series);
    writeScript(script, data, pngPath, title, xLabel, yLabel, series, shaded, shadedLabel);
    const int status = runGnuplot(gnuplot, script, errors);
    std::error_code ec;
    if (status != 0 || !fs::is_regular_file(pngPath, ec) || fs::file_size(pngPath, ec) == 0) {
        const std::string why = status < 0 ? "could not be run" : "failed: " + firstLines(errors, 2);
        throw std::runtime_error("gnuplot " + why + " (script kept in " + script.string() + ")");
    }
    fs::remove_all(dir, ec);
}

}  // namespace eigentrack::host
