// eigentrack: host tools over the eigentrack core.
#include <cstdio>
#include <cstring>

#include "commands.hpp"

namespace {

struct Subcommand {
    const char *name;
    int (*run)(int, char **);
    const char *summary;
};

constexpr Subcommand kSubcommands[] = {
    {"render", eigentrack::cli::render, "render a ground-truth sequence from BVH motion"},
    {"track", eigentrack::cli::track, "track a person in recorded frames"},
    {"eval", eigentrack::cli::eval, "score tracked motion against the truth"},
    {"record", eigentrack::cli::record, "record camera frames to Y4M with their timestamps"},
    {"train", eigentrack::cli::train, "learn the posture eigenbasis from motion capture"},
    {"inspect", eigentrack::cli::inspect, "print a posture basis file"},
    {"complete", eigentrack::cli::complete, "fill in hidden joints of a motion from the eigenbasis"},
    {"complete-bench", eigentrack::cli::completeBench, "benchmark the completion methods on held-out motion"},
    {"overlay", eigentrack::cli::overlay, "draw the tracked body over the frames; angle plot"},
};

void printUsage(std::FILE *out)
{
    std::fprintf(out, "usage: eigentrack <command> [options]\n\ncommands:\n");
    for (const auto &c : kSubcommands) std::fprintf(out, "  %-15s %s\n", c.name, c.summary);
    std::fprintf(out, "\n'eigentrack <command> --help' describes each command.\n");
}

}  // namespace

int main(int argc, char **argv)
{
    if (argc < 2) {
        printUsage(stderr);
        return 2;
    }
    if (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
        printUsage(stdout);
        return 0;
    }
    for (const auto &c : kSubcommands)
        if (!std::strcmp(argv[1], c.name)) return c.run(argc - 1, argv + 1);
    std::fprintf(stderr, "eigentrack: unknown command '%s' (see eigentrack --help)\n", argv[1]);
    return 2;
}
