// Placeholder until the track subcommand lands (being written now).
#include "commands.hpp"
#include "eigentrack/host/cli.hpp"

namespace eigentrack::cli {
int track(int, char **) { return host::fail("track", "not built yet"); }
}  // namespace eigentrack::cli
