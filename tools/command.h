#pragma once
// The `jointsynth` CLI's subcommands. Each lives in its own tools/<name>_command.cc, parses its
// arguments, calls the libraries and prints. Exit codes (docs/commands.md#conventions, docs/method.md#volume-constraint):
//   0 success, 1 bad input or a failed run, 2 bad usage, 3 an infeasible pose (a result, not an error).

namespace jointsynth::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInfeasible = 3;

/// argv[0] is the subcommand's name.
using CommandMain = int (*)(int argc, char** argv);

struct Command {
  const char* name;
  const char* summary;
  CommandMain run;
};

}  // namespace jointsynth::tools
