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
};

void printUsage(std::FILE *out)
{
    std::fprintf(out, "usage: eigentrack <command> [options]\n\ncommands:\n");
    for (const auto &c : kSubcommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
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
