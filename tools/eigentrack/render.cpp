// Placeholder until the render subcommand lands (being written now).
#include "commands.hpp"
#include "eigentrack/host/cli.hpp"

namespace eigentrack::cli {
int render(int, char **) { return host::fail("render", "not built yet"); }
}  // namespace eigentrack::cli
