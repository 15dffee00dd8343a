// eigentrack record: frames from a camera (or a file) to Y4M, with a sidecar
// of sequence numbers and capture times, so that what a device saw can be
// replayed on the host (docs/hal.md).
#include <csignal>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "eigentrack/hal/any_source.hpp"
#include "eigentrack/hal/timestamp_log.hpp"
#include "eigentrack/host/cli.hpp"
#include "eigentrack/y4m.hpp"

namespace eigentrack::cli {

namespace {

volatile std::sig_atomic_t gStop = 0;

void onSignal(int)
{
    gStop = 1;
}

void check(const Status &status)
{
    if (!status.isOk()) throw std::runtime_error(status.message());
}

// clip.y4m → clip.frames.csv
std::string sidecarPath(const std::string &out)
{
    const std::string stem = out.size() > 4 && out.compare(out.size() - 4, 4, ".y4m") == 0 ? out.substr(0, out.size() - 4) : out;
    return stem + ".frames.csv";
}

int run(const host::CommandLine &cl)
{
    if (!cl.has("source")) throw std::runtime_error("--source is required (v4l2:/dev/video0, libcamera:0, file:clip.y4m)");
    if (!cl.has("out")) throw std::runtime_error("--out clip.y4m is required");
    const std::string out = cl.get("out");
    const std::string sidecar = cl.has("timestamps") ? cl.get("timestamps") : sidecarPath(out);
    Expected<hal::SourceSpec> spec = hal::parseSourceSpec(cl.get("source").c_str());
    check(spec.status());

    hal::SourceSettings settings;
    settings.width = cl.getInt("width");
    settings.height = cl.getInt("height");
    settings.fps = cl.getDouble("fps");
    hal::Y4mSourceOptions fileOptions;
    fileOptions.paced = !cl.flagSet("unpaced");
    auto source = std::make_unique<hal::AnySource>();
    check(source->create(*spec, fileOptions));
    check((*source)->open(settings));

    // The rate the source negotiated, as a fraction for the Y4M header.
    const double fps = (*source)->frameRate() > 0 ? (*source)->frameRate() : settings.fps;
    int fpsNum = static_cast<int>(std::lround(fps * 1000)), fpsDen = 1000;
    const int divisor = std::gcd(fpsNum, fpsDen);
    fpsNum /= divisor;
    fpsDen /= divisor;
    const int frames = cl.has("seconds") ? static_cast<int>(std::lround(cl.getDouble("seconds") * fps)) : cl.getInt("frames");
    if (frames <= 0) throw std::runtime_error("nothing to record: --frames or --seconds must be positive");

    Y4mWriter writer;
    check(writer.open(out.c_str(), (*source)->width(), (*source)->height(), fpsNum, fpsDen, Y4mColour::Mono));
    hal::TimestampLog log;
    check(log.open(sidecar.c_str()));
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    check((*source)->start());
    const int timeoutMs = cl.getInt("timeout-ms");
    int written = 0;
    while (written < frames && !gStop) {
        Expected<hal::Frame> frame = (*source)->waitFrame(timeoutMs);
        if (!frame.isOk()) {
            if (isEndOfStream(frame.status())) break;
            if (hal::isTimeout(frame.status()) && !gStop) continue;
            if (gStop) break;
            check(frame.status());
        }
        check(writer.writeFrame(frame->view()));
        check(log.append(written, frame->sequence, frame->timestampNs));
        check((*source)->release(*frame));
        ++written;
    }
    (void)(*source)->stop();
    check(writer.close());
    check(log.close());
    const hal::SourceStats &stats = (*source)->stats();
    std::printf("recorded %d frames (%d x %d, %d:%d fps) from %s: %lld dropped, %lld error frames, %lld timeouts; "
                "frames in %s, timestamps in %s\n",
                written, (*source)->width(), (*source)->height(), fpsNum, fpsDen, (*source)->name(), stats.dropped,
                stats.errorFrames, stats.timeouts, out.c_str(), sidecar.c_str());
    (*source)->close();
    return 0;
}

}  // namespace

int record(int argc, char **argv)
{
    host::CommandLine cl("record", "Records camera frames to Y4M with a sidecar of sequence numbers and capture "
                                   "times (docs/hal.md).");
    cl.option("source", "v4l2:/dev/videoN | libcamera:N | file:clip.y4m")
        .option("out", "recorded frames (Y4M, luma only)")
        .option("timestamps", "sidecar: frame,sequence,timestamp_ns per line (default: <out>.frames.csv)")
        .option("frames", "frames to record", "300")
        .option("seconds", "record this long instead (at the source's rate)")
        .option("width", "requested width", "320")
        .option("height", "requested height", "240")
        .option("fps", "requested frame rate", "30")
        .option("timeout-ms", "wait this long for each frame before trying again", "2000")
        .flag("unpaced", "file: sources: read as fast as possible instead of at the file's rate");
    if (!cl.parse(argc, argv)) return cl.helpShown() ? 0 : 2;
    try {
        return run(cl);
    } catch (const std::exception &e) {
        return host::fail("record", e.what());
    }
}

}  // namespace eigentrack::cli
