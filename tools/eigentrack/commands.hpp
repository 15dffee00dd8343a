#pragma once
// The subcommands of `eigentrack`; each returns the process exit status.

namespace eigentrack::cli {

int render(int argc, char **argv);
int track(int argc, char **argv);
int eval(int argc, char **argv);
int record(int argc, char **argv);  // record.cpp (hal/)
int train(int argc, char **argv);
int inspect(int argc, char **argv);
int complete(int argc, char **argv);
int completeBench(int argc, char **argv);
int overlay(int argc, char **argv);  // overlay.cpp: the tracked body over the frames

}  // namespace eigentrack::cli
