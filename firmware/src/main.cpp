// eigentrackd: the on-device program (docs/firmware.md). Reads its
// configuration, then tracks until SIGINT or SIGTERM, the end of a file
// source, or run.max_frames.
#include <csignal>
#include <cstdio>
#include <cstring>

#include "eigentrack/firmware/daemon.hpp"

namespace {

using namespace eigentrack;
using namespace eigentrack::firmware;

volatile std::sig_atomic_t gStop = 0;

void onStopSignal(int)
{
    gStop = 1;
}

// Megabytes: static, as everything on the device.
Daemon gDaemon;
DaemonConfig gConfig;
char gText[16384];

void printUsage(std::FILE *out)
{
    std::fprintf(out,
                 "usage: eigentrackd [--config FILE] [--set KEY=VALUE]... [--source SPEC] [--print-config]\n"
                 "\n"
                 "Tracks a person's 3D pose from a camera and streams it as JSON lines, a BVH\n"
                 "recording and VMC (OSC over UDP). The configuration keys and their defaults\n"
                 "are in docs/firmware.md; --print-config shows the effective configuration.\n"
                 "\n"
                 "  --config FILE     JSON configuration file\n"
                 "  --set KEY=VALUE   override one key, e.g. --set output.bvh=take.bvh (repeatable)\n"
                 "  --source SPEC     the same as --set source=SPEC: v4l2:/dev/video0, libcamera:0,\n"
                 "                    file:clip.y4m\n"
                 "  --print-config    print the configuration and exit\n");
}

int fail(const Status &status)
{
    std::fprintf(stderr, "eigentrackd: %s\n", status.message());
    return 1;
}

}  // namespace

int main(int argc, char **argv)
{
    bool printConfig = false;
    // The file first, whatever its place, so that --set overrides it.
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) {
            const Status loaded = loadConfigFile(argv[i + 1], gConfig);
            if (!loaded) return fail(loaded);
        }
    }
    for (int i = 1; i < argc; ++i) {
        const char *arg = argv[i];
        if (!std::strcmp(arg, "--help") || !std::strcmp(arg, "-h")) {
            printUsage(stdout);
            return 0;
        }
        if (!std::strcmp(arg, "--print-config")) {
            printConfig = true;
            continue;
        }
        const bool takesValue = !std::strcmp(arg, "--config") || !std::strcmp(arg, "--set") || !std::strcmp(arg, "--source");
        if (!takesValue) {
            std::fprintf(stderr, "eigentrackd: unknown argument '%s' (see --help)\n", arg);
            return 2;
        }
        if (i + 1 >= argc) {
            std::fprintf(stderr, "eigentrackd: %s needs a value\n", arg);
            return 2;
        }
        const char *value = argv[++i];
        Status status;
        if (!std::strcmp(arg, "--set")) {
            status = applyOverride(value, gConfig);
        } else if (!std::strcmp(arg, "--source")) {
            std::snprintf(gText, sizeof(gText), "source=%s", value);
            status = applyOverride(gText, gConfig);
        }
        if (!status) return fail(status);
    }
    if (printConfig) {
        const Status formatted = formatConfig(gConfig, gText, sizeof(gText));
        if (!formatted) return fail(formatted);
        std::printf("%s\n", gText);
        return 0;
    }

    struct sigaction action = {};
    action.sa_handler = onStopSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    std::signal(SIGPIPE, SIG_IGN);  // a VMC receiver or a JSON reader that goes away is not fatal

    const Status ready = gDaemon.setUp(gConfig);
    if (!ready) {
        (void)gDaemon.shutDown(ready.message());
        return fail(ready);
    }
    const Status ran = gDaemon.run(gStop);
    if (!ran) return fail(ran);
    return 0;
}
