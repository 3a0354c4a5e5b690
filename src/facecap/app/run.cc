#include "facecap/app/run.h"

#include <CLI/CLI.hpp>

#include "facecap/app/commands.h"
#include "facecap/app/exit_codes.h"
#include "facecap/util/error.h"

namespace facecap::app {

int Run(int argc, const char* const* argv, std::ostream& err) {
  CLI::App app(
      "facecap: facial expression capture with synchronised cameras and a muscle-based "
      "face model.",
      "facecap");
  app.set_version_flag("--version", std::string("facecap ") + FACECAP_VERSION);
  app.require_subcommand(1);
  app.footer(kExitCodesHelp);

  AddRigCommand(app);
  AddDemoCommand(app);
  AddDetectCommand(app);
  AddBenchCommand(app);
  AddTrackCommand(app);
  AddSolveCommand(app);
  AddEvaluateCommand(app);
  AddEvaluateReconstructionCommand(app);
  AddFaceCommand(app);
  AddCalibrateCommand(app);
  AddSimulateCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& success) {
    return app.exit(success);  // --help and --version.
  } catch (const CLI::ParseError& error) {
    app.exit(error);
    return kExitUsage;
  } catch (const Error& error) {
    err << "facecap: error: " << error.what() << '\n';
    return error.kind() == ErrorKind::kBadInput ? kExitBadInput : kExitFailure;
  } catch (const std::exception& error) {
    err << "facecap: failure: " << error.what() << '\n';
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace facecap::app
