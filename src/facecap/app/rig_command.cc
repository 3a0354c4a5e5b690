// facecap rig check RIG: prints the cameras, baselines and angles between optical axes of a
// rig file, or the validation error (exit 3).

#include <iomanip>
#include <iostream>

#include "facecap/app/commands.h"
#include "facecap/camera/rig_io.h"
#include "facecap/camera/rig_summary.h"

namespace facecap::app {

void AddRigCommand(CLI::App& app) {
  CLI::App* rig = app.add_subcommand("rig", "Inspect a camera rig file (rig.yaml).");
  rig->require_subcommand(1);
  CLI::App* check = rig->add_subcommand(
      "check", "Validate RIG and print its cameras, baselines (mm) and axis angles (deg).");
  auto path = std::make_shared<std::string>();
  check->add_option("RIG", *path, "rig.yaml (OpenCV FileStorage YAML)")->required();
  check->callback([path] { PrintRigSummary(ReadRig(*path), *path, std::cout); });
}

}  // namespace facecap::app
