#pragma once

// One file per subcommand (DESIGN.md, Layout): each Add*Command declares its options on `app`
// and sets the callback that runs it. Callbacks throw facecap::Error for bad input; main maps
// errors to exit codes (exit_codes.h).

#include <CLI/CLI.hpp>

namespace facecap::app {

void AddRigCommand(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddDetectCommand(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddTrackCommand(CLI::App& app);
void AddSolveCommand(CLI::App& app);
void AddEvaluateCommand(CLI::App& app);
void AddEvaluateReconstructionCommand(CLI::App& app);
void AddFaceCommand(CLI::App& app);
void AddCalibrateCommand(CLI::App& app);
void AddSimulateCommand(CLI::App& app);

}  // namespace facecap::app
