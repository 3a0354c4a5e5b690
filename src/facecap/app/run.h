#pragma once

#include <ostream>

namespace facecap::app {

// Parses argv, runs the chosen subcommand and returns its exit code (exit_codes.h). Errors are
// printed as one line on `err`. main() is this and nothing else, so tests can call it.
int Run(int argc, const char* const* argv, std::ostream& err);

}  // namespace facecap::app
