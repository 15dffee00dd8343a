#pragma once
// The subcommands of `eigentrack`; each returns the process exit status.

namespace eigentrack::cli {

int render(int argc, char **argv);
int track(int argc, char **argv);
int eval(int argc, char **argv);

}  // namespace eigentrack::cli
