// Placeholder until the eval subcommand lands (being written now).
#include "commands.hpp"
#include "eigentrack/host/cli.hpp"

namespace eigentrack::cli {
int eval(int, char **) { return host::fail("eval", "not built yet"); }
}  // namespace eigentrack::cli
