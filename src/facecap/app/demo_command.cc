// facecap demo: the main job on the built-in default. Until the capture pipeline exists it
// builds the paper's three-camera rig, writes it, reads it back, checks it and says what the
// demo will grow into.

#include <filesystem>
#include <iostream>

#include "facecap/app/commands.h"
#include "facecap/camera/rig_io.h"
#include "facecap/camera/rig_summary.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/util/atomic_file.h"

namespace facecap::app {

void AddDemoCommand(CLI::App& app) {
  CLI::App* demo = app.add_subcommand("demo", "Run facecap on the built-in default take.");
  auto out = std::make_shared<std::string>("facecap-demo");
  demo->add_option("--out", *out, "output folder")->capture_default_str();
  demo->callback([out] {
    const std::filesystem::path dir(*out);
    EnsureWritableDirectory(dir);
    const std::filesystem::path rig_path = dir / "rig.yaml";
    WriteRig(MakePaperRig(), rig_path);
    std::cout << "facecap demo: wrote the paper's three-camera rig to " << rig_path.string()
              << " and read it back:\n\n";
    PrintRigSummary(ReadRig(rig_path), rig_path.string(), std::cout);
    std::cout << "\nSo far the demo covers the camera rig; simulation, marker extraction, "
                 "reconstruction, tracking and the muscle solve join it as they are built.\n";
  });
}

}  // namespace facecap::app
