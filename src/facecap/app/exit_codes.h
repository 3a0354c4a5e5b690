#pragma once

// facecap's exit codes, documented in `facecap --help` and the README.

namespace facecap::app {

enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,   // Something failed while running.
  kExitUsage = 2,     // Bad command line.
  kExitBadInput = 3,  // The input data or files are wrong.
};

inline constexpr const char* kExitCodesHelp =
    "Exit codes: 0 ok, 1 failure while running, 2 bad usage, 3 bad input data.";

}  // namespace facecap::app
