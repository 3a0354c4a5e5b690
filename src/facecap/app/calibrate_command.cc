// facecap calibrate DIR --board SPEC --out rig.yaml: calibrates every camera of a capture folder
// (paper section 2.2) and writes the rig and calibration_report.json beside it. Nothing is
// written when the input is bad. --truth RIG holds the result against a known rig (a simulated
// take's truth/rig.yaml) and adds the accuracy to the report.

#include <filesystem>
#include <iostream>
#include <optional>

#include "facecap/app/commands.h"
#include "facecap/calib/calibration_report.h"
#include "facecap/calib/capture_calibration.h"
#include "facecap/camera/rig_io.h"
#include "facecap/util/atomic_file.h"

namespace facecap::app {

void AddCalibrateCommand(CLI::App& app) {
  CLI::App* calibrate = app.add_subcommand(
      "calibrate",
      "Calibrate a camera rig from images of a board: DIR holds one image folder (cam0/, cam1/, "
      "...) or one video (cam0.mkv, ...) per camera; writes the rig and calibration_report.json "
      "beside it.");
  auto dir = std::make_shared<std::string>();
  auto board = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("rig.yaml");
  auto truth = std::make_shared<std::string>();
  calibrate->add_option("DIR", *dir, "capture folder")->required();
  calibrate
      ->add_option("--board", *board,
                   "checkerboard:COLSxROWS:SQUARE_MM (inner corners) or "
                   "charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICTIONARY (squares)")
      ->required();
  calibrate->add_option("--out", *out, "rig file to write")->capture_default_str();
  calibrate->add_option("--truth", *truth,
                        "a known rig of the same cameras (e.g. a simulated take's "
                        "truth/rig.yaml): report the calibration's errors against it");
  calibrate->callback([dir, board, out, truth] {
    const BoardSpec spec = ParseBoardSpec(*board, "--board");
    // Read before calibrating: a bad truth file stops the run before any work or output.
    const std::optional<Rig> truth_rig =
        truth->empty() ? std::nullopt : std::optional<Rig>(ReadRig(*truth));
    const std::filesystem::path rig_path(*out);
    const std::filesystem::path out_dir =
        rig_path.has_parent_path() ? rig_path.parent_path() : std::filesystem::path(".");
    EnsureWritableDirectory(out_dir);
    const RigCalibration calibration = CalibrateCaptureFolder(*dir, spec, {}, true);
    const std::optional<RigAccuracy> accuracy =
        truth_rig ? std::optional<RigAccuracy>(MeasureRigAccuracy(*truth_rig, calibration.rig))
                  : std::nullopt;
    WriteRig(calibration.rig, rig_path);
    const std::filesystem::path report_path = out_dir / "calibration_report.json";
    WriteCalibrationReport(calibration, spec, report_path, accuracy ? &*accuracy : nullptr);
    PrintCalibrationReport(calibration, std::cout);
    if (accuracy) PrintRigAccuracy(*accuracy, std::cout);
    std::cout << "wrote " << rig_path.string() << " and " << report_path.string() << '\n';
  });
}

}  // namespace facecap::app
