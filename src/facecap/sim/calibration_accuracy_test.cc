// Issue 6's accuracy figures on the simulator's calibration preset: `facecap simulate --preset
// calibration` (the paper's three cameras, lens distortion, blur and noise) calibrated from its
// images as `facecap calibrate` does, held against the take's truth rig.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include "facecap/calib/capture_calibration.h"
#include "facecap/calib/rig_accuracy.h"
#include "facecap/camera/rig_io.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/sim/calibration_take.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

// Seeds 1 (the default) and 3: with k3 free, seed 3's camera 1 took k2 = 0.29, k3 < 0 for the
// truth's k2 = 0.05, k3 = 0, and its model missed by 0.32 px at the image corners.
class CalibrationAccuracyTest : public ::testing::TestWithParam<uint64_t> {};

TEST_P(CalibrationAccuracyTest, ThePresetMeetsIssueSixsFigures) {
  const fs::path take =
      fs::temp_directory_path() / ("facecap_calibration_accuracy_" + std::to_string(::getpid()) +
                                   "_" + std::to_string(GetParam()));
  fs::remove_all(take);
  const Rig rig = MakePaperRig();
  CalibrationTakeOptions options;  // The preset's defaults: checkerboard:9x6:25, 24 views.
  options.seed = GetParam();
  options.show_progress = false;
  options.target_in_rig = StandardRigTargetInRig(rig);
  WriteCalibrationTake(rig, options, take);

  const RigCalibration calibration = CalibrateCaptureFolder(take, ParseBoardSpec(options.board));
  const RigAccuracy accuracy =
      MeasureRigAccuracy(ReadRig(take / "truth" / "rig.yaml"), calibration.rig);
  PrintRigAccuracy(accuracy, std::cout);
  std::cout << "rms " << calibration.rms_px << " px\n";
  EXPECT_LT(accuracy.MaxFocalErrorPercent(), 0.2);
  EXPECT_LT(accuracy.MaxPrincipalPointPx(), 1.5);
  EXPECT_LT(accuracy.MaxModelPx(), 0.3);
  EXPECT_LT(accuracy.MaxBaselineMm(), 0.2);
  EXPECT_LT(accuracy.MaxRelativeRotationDeg(), 0.05);
  EXPECT_LE(calibration.rms_px, 0.15);
  // Only views that do not show a camera the whole board may be lost, as with a real rig: never
  // one of the views every camera sees whole (every third, calibration_take.h).
  for (const CameraCalibrationResult& camera : calibration.cameras) {
    for (const RejectedView& view : camera.views_rejected) {
      EXPECT_EQ(view.reason, "board not found") << view.name;
      EXPECT_NE(view.view % 3, 0) << view.name;
    }
  }
  fs::remove_all(take);
}

INSTANTIATE_TEST_SUITE_P(Seeds, CalibrationAccuracyTest, ::testing::Values(1, 3));

}  // namespace
}  // namespace facecap
