#include "facecap/calib/rig_calibration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <tuple>

#include "facecap/calib/rig_accuracy.h"
#include "facecap/calib/synthetic_board_views.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

constexpr double kNoisePx = 0.1;

// Issue 6's accuracy figures against the truth rig (rig_accuracy.h), printed.
RigAccuracy PrintAccuracy(const Rig& truth, const RigCalibration& calibration,
                          const std::string& label) {
  const RigAccuracy accuracy = MeasureRigAccuracy(truth, calibration.rig);
  std::cout << label << ": focal " << accuracy.MaxFocalErrorPercent() << " %, principal point "
            << accuracy.MaxPrincipalPointPx() << " px, model " << accuracy.MaxModelPx()
            << " px (lens alone " << accuracy.MaxLensPx() << " px), baseline "
            << accuracy.MaxBaselineMm() << " mm, rotation " << accuracy.MaxRelativeRotationDeg()
            << " deg, rms " << calibration.rms_px << " px, adjustment "
            << calibration.bundle_adjustment.seconds << " s ("
            << calibration.bundle_adjustment.iterations << " iterations)\n";
  EXPECT_TRUE(calibration.bundle_adjustment.converged) << calibration.bundle_adjustment.message;
  return accuracy;
}

void ExpectIssueSixAccuracy(const Rig& truth, const RigCalibration& calibration,
                            const std::string& label) {
  const RigAccuracy accuracy = PrintAccuracy(truth, calibration, label);
  EXPECT_LT(accuracy.MaxFocalErrorPercent(), 0.2);
  EXPECT_LT(accuracy.MaxPrincipalPointPx(), 1.5);
  EXPECT_LT(accuracy.MaxModelPx(), 0.3);
  EXPECT_LT(accuracy.MaxBaselineMm(), 0.2);
  EXPECT_LT(accuracy.MaxRelativeRotationDeg(), 0.05);
  EXPECT_LE(calibration.rms_px, 0.15);
}

// A large ChArUco board (13 x 10 corners, 390 x 300 mm): held at 0.7-0.9 m it fills most of
// each 640x480 image, reaching into the corners where the distortion is strongest, and is
// often seen in part.
BoardSpec LargeCharuco() { return ParseBoardSpec("charuco:14x11:30:22:DICT_4X4_250"); }
constexpr int kLargeCharucoMinCorners = 40;

// `view_count` views of the large board, each seen by every camera in at least 40 corners.
testing::SyntheticBoardViews LargeCharucoViews(const Rig& truth, int view_count, unsigned seed) {
  return testing::MakeSyntheticBoardViews(truth, LargeCharuco(), StandardRigTargetInRig(truth),
                                          view_count, kNoisePx, kLargeCharucoMinCorners, seed);
}

BoardSpec Checkerboard() { return ParseBoardSpec("checkerboard:9x6:30"); }

TEST(RigCalibrationTest, ReproducesThePaperRigFromBoardsSeenByAllCameras) {
  const Rig truth = MakePaperRig();
  const BoardSpec board = LargeCharuco();
  const testing::SyntheticBoardViews views = LargeCharucoViews(truth, 24, 1);
  const RigCalibration calibration = CalibrateRig(board, views.cameras);
  ExpectIssueSixAccuracy(truth, calibration, "all cameras");
  for (const CameraCalibrationResult& camera : calibration.cameras) {
    EXPECT_EQ(camera.views_used, 24) << camera.name;
    EXPECT_TRUE(camera.views_rejected.empty()) << camera.name;
    EXPECT_EQ(camera.outlier_corners, 0) << camera.name;
    // Gaussian noise of 0.1 px per coordinate: the RMS of the 2-D error is near 0.1 sqrt(2).
    EXPECT_NEAR(camera.rms_px, kNoisePx * std::sqrt(2.0), 0.01) << camera.name;
  }
  // Every board pose is recovered too.
  for (size_t t = 0; t < views.rig_from_board.size(); ++t) {
    ASSERT_TRUE(calibration.rig_from_board[t].has_value());
    EXPECT_LT(
        (calibration.rig_from_board[t]->translation - views.rig_from_board[t].translation).norm(),
        2.0);
  }
}

TEST(RigCalibrationTest, ChainsThroughACameraWhenAPairSharesNoView) {
  const Rig truth = MakePaperRig();
  const BoardSpec board = LargeCharuco();
  // Views 0-19 are seen by cameras 0 and 1, views 20-39 by cameras 1 and 2: camera 2 shares
  // views only with camera 1.
  const auto sees = [](int camera, int view) { return view < 20 ? camera != 2 : camera != 0; };
  const testing::SyntheticBoardViews views = testing::MakeSyntheticBoardViews(
      truth, board, StandardRigTargetInRig(truth), 40, kNoisePx, kLargeCharucoMinCorners, 2, sees);
  const RigCalibration calibration = CalibrateRig(board, views.cameras);
  ASSERT_EQ(calibration.spanning_tree.size(), 2u);
  EXPECT_EQ(calibration.spanning_tree[0], std::make_pair(0, 1));
  EXPECT_EQ(calibration.spanning_tree[1], std::make_pair(1, 2));
  ExpectIssueSixAccuracy(truth, calibration, "chain");
  EXPECT_EQ(calibration.cameras[2].views_used, 20);
  ASSERT_EQ(calibration.cameras[2].views_rejected.size(), 20u);
  EXPECT_EQ(calibration.cameras[2].views_rejected[0].reason, "board not found");
}

TEST(RigCalibrationTest, EstimatesK3WhereTheCornersShowIt) {
  // The paper rig's lenses have k3 = 0, except camera 1's here: k3 = 6 moves a pixel at the image
  // corner (r = 0.33) by 3 px, more than k2 alone can take up.
  Rig truth = MakePaperRig();
  truth.cameras[1].distortion.k3 = 6.0;
  const BoardSpec board = LargeCharuco();
  const testing::SyntheticBoardViews views = LargeCharucoViews(truth, 24, 4);
  const RigCalibration calibration = CalibrateRig(board, views.cameras);
  for (int c = 0; c < truth.size(); ++c) {
    const CameraCalibrationResult& camera = calibration.cameras[c];
    std::cout << camera.name << ": k3 evidence " << camera.k3_evidence << ", k3 "
              << calibration.rig.cameras[c].distortion.k3 << "\n";
    EXPECT_EQ(camera.k3_estimated, c == 1) << camera.name;
    if (c != 1) {
      EXPECT_EQ(calibration.rig.cameras[c].distortion.k3, 0.0) << camera.name;
    }
  }
  EXPECT_NEAR(calibration.rig.cameras[1].distortion.k3, 6.0, 2.0);
  const double model_px = PrintAccuracy(truth, calibration, "k3 where shown").MaxModelPx();
  EXPECT_LT(model_px, 0.3);

  // Held at 0 on every camera, camera 1's model misses by far more.
  RigCalibrationOptions held_k3;
  held_k3.min_k3_evidence = std::numeric_limits<double>::infinity();
  const RigCalibration held = CalibrateRig(board, views.cameras, held_k3);
  EXPECT_FALSE(held.cameras[1].k3_estimated);
  EXPECT_GT(PrintAccuracy(truth, held, "k3 held at 0").MaxModelPx(), 2 * model_px);
}

TEST(RigCalibrationTest, CountsPartlySeenCharucoBoards) {
  const Rig truth = MakePaperRig();
  const BoardSpec board = LargeCharuco();
  // At least 20 of 130 corners: boards that reach far past an image border still count.
  const testing::SyntheticBoardViews views = testing::MakeSyntheticBoardViews(
      truth, board, StandardRigTargetInRig(truth), 30, kNoisePx, 20, 3);
  int partial_views = 0, corners_seen = 0;
  for (const CameraBoardViews& camera : views.cameras) {
    for (const auto& seen : camera.observations) {
      partial_views += seen->size() < board.CornerCount();
      corners_seen += seen->size();
    }
  }
  ASSERT_GE(partial_views, 60);  // Of 90 camera views.
  const RigCalibration calibration = CalibrateRig(board, views.cameras);
  ExpectIssueSixAccuracy(truth, calibration, "partial charuco");
  int corners_used = 0;
  for (const CameraCalibrationResult& camera : calibration.cameras) {
    EXPECT_EQ(camera.views_used, 30) << camera.name;
    corners_used += camera.corners_used;
  }
  EXPECT_EQ(corners_used, corners_seen);
}

TEST(RigCalibrationTest, FullCheckerboardViews) {
  // A 9x6 checkerboard of 30 mm squares (240 x 150 mm) seen whole by all cameras: it covers
  // little of the image at 0.8 m, so the principal point and the rotations are known less well
  // than with the large board, but every corner of every view counts.
  const Rig truth = MakePaperRig();
  const BoardSpec board = ParseBoardSpec("checkerboard:9x6:30");
  const testing::SyntheticBoardViews views = testing::MakeSyntheticBoardViews(
      truth, board, StandardRigTargetInRig(truth), 24, kNoisePx, board.CornerCount(), 1);
  const RigCalibration calibration = CalibrateRig(board, views.cameras);
  const RigAccuracy accuracy = PrintAccuracy(truth, calibration, "checkerboard 9x6");
  EXPECT_LT(accuracy.MaxFocalErrorPercent(), 0.2);
  EXPECT_LT(accuracy.MaxBaselineMm(), 0.2);
  EXPECT_LE(calibration.rms_px, 0.15);
  EXPECT_LT(accuracy.MaxPrincipalPointPx(), 3.0);
  EXPECT_LT(accuracy.MaxRelativeRotationDeg(), 0.15);
  EXPECT_LT(accuracy.MaxModelPx(), 1.5);
  for (const CameraCalibrationResult& camera : calibration.cameras) {
    EXPECT_EQ(camera.corners_used, 24 * 54) << camera.name;
  }
}

TEST(RigCalibrationTest, RobustToGrossCornerOutliers) {
  const Rig truth = MakePaperRig();
  const BoardSpec board = LargeCharuco();
  testing::SyntheticBoardViews views = LargeCharucoViews(truth, 24, 1);
  // 15 corners (a few per camera) moved by 8-40 px, as a mis-detected corner would be.
  std::mt19937 random(5);
  std::uniform_int_distribution<int> camera_index(0, 2), view_index(0, 23);
  std::uniform_real_distribution<double> shift(8.0, 40.0), angle(0, 2 * std::numbers::pi);
  std::vector<std::tuple<int, int, int>> chosen;
  while (chosen.size() < 15) {
    const int c = camera_index(random), t = view_index(random);
    BoardObservation& seen = *views.cameras[c].observations[t];
    const int i = std::uniform_int_distribution<int>(0, seen.size() - 1)(random);
    if (std::find(chosen.begin(), chosen.end(), std::make_tuple(c, t, i)) != chosen.end()) {
      continue;
    }
    chosen.emplace_back(c, t, i);
    const double a = angle(random);
    seen.corners_px[i] += shift(random) * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  const RigCalibration calibration = CalibrateRig(board, views.cameras);
  ExpectIssueSixAccuracy(truth, calibration, "outliers");
  EXPECT_EQ(calibration.bundle_adjustment.outlier_corners, 15);
  for (const CameraCalibrationResult& camera : calibration.cameras) {
    EXPECT_EQ(camera.views_used, 24) << camera.name;  // A few bad corners do not cost the view.
  }
}

TEST(RigCalibrationTest, ReportsEachViewsCornerErrors) {
  const Rig truth = MakePaperRig();
  const BoardSpec board = LargeCharuco();
  testing::SyntheticBoardViews views = LargeCharucoViews(truth, 24, 1);
  // Camera 1's view 7 blurred: its corners have 0.6 px of noise per coordinate, not 0.1.
  std::mt19937 random(3);
  std::normal_distribution<double> noise(0.0, 0.6);
  for (Eigen::Vector2d& corner : views.cameras[1].observations[7]->corners_px) {
    corner += Eigen::Vector2d(noise(random), noise(random));
  }
  const RigCalibration calibration = CalibrateRig(board, views.cameras);
  for (int c = 0; c < truth.size(); ++c) {
    const CameraCalibrationResult& camera = calibration.cameras[c];
    ASSERT_EQ(camera.view_errors.size(), 24u) << camera.name;
    int corners = 0;
    double squared = 0;
    for (const ViewError& view : camera.view_errors) {
      EXPECT_EQ(view.corners, views.cameras[c].observations[view.view]->size()) << view.name;
      EXPECT_GE(view.max_px, view.rms_px) << view.name;
      corners += view.corners;
      squared += view.rms_px * view.rms_px * view.corners;
      if (c == 1 && view.view == 7) {
        EXPECT_NEAR(view.rms_px, 0.6 * std::sqrt(2.0), 0.15) << view.name;
      } else {
        EXPECT_LT(view.rms_px, 0.25) << view.name;
      }
    }
    // The views' errors make up the camera's.
    EXPECT_EQ(corners, camera.corners_used) << camera.name;
    EXPECT_NEAR(std::sqrt(squared / corners), camera.rms_px, 1e-9) << camera.name;
  }
  EXPECT_EQ(calibration.cameras[1].view_errors[7].name, views.cameras[1].view_names[7]);
}

TEST(RigCalibrationTest, RejectsViewsWithReasons) {
  const Rig truth = MakePaperRig();
  const BoardSpec board = Checkerboard();
  testing::SyntheticBoardViews views = testing::MakeSyntheticBoardViews(
      truth, board, StandardRigTargetInRig(truth), 24, kNoisePx, board.CornerCount(), 6);
  CameraBoardViews& camera1 = views.cameras[1];
  camera1.observations[3].reset();
  camera1.observations[5]->corner_ids.resize(5);
  camera1.observations[5]->corners_px.resize(5);
  // Numbered from the opposite corner: fine for camera 1 alone, wrong for the rig.
  std::reverse(camera1.observations[7]->corners_px.begin(),
               camera1.observations[7]->corners_px.end());
  const RigCalibration calibration = CalibrateRig(board, views.cameras);
  const std::vector<RejectedView>& rejected = calibration.cameras[1].views_rejected;
  ASSERT_EQ(rejected.size(), 3u);
  EXPECT_EQ(rejected[0].view, 3);
  EXPECT_EQ(rejected[0].name, "cam1/3.png");
  EXPECT_EQ(rejected[0].reason, "board not found");
  EXPECT_EQ(rejected[1].view, 5);
  EXPECT_NE(rejected[1].reason.find("too few corners: 5"), std::string::npos) << rejected[1].reason;
  EXPECT_EQ(rejected[2].view, 7);
  EXPECT_NE(rejected[2].reason.find("inconsistent with the other cameras"), std::string::npos)
      << rejected[2].reason;
  EXPECT_EQ(calibration.cameras[1].views_used, 21);
  EXPECT_LE(calibration.rms_px, 0.15);
}

// The message of the facecap::Error `calibrate` throws; fails the test when it throws none or
// another kind.
template <typename Function>
std::string BadInputMessage(Function calibrate) {
  try {
    calibrate();
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    return error.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

class RigCalibrationBadInputTest : public ::testing::Test {
 protected:
  RigCalibrationBadInputTest()
      : truth_(MakePaperRig()),
        board_(Checkerboard()),
        views_(testing::MakeSyntheticBoardViews(truth_, board_, StandardRigTargetInRig(truth_), 12,
                                                kNoisePx, board_.CornerCount(), 7)) {}
  Rig truth_;
  BoardSpec board_;
  testing::SyntheticBoardViews views_;
};

TEST_F(RigCalibrationBadInputTest, DifferentViewCounts) {
  views_.cameras[2].observations.pop_back();
  views_.cameras[2].view_names.pop_back();
  const std::string message = BadInputMessage([&] { CalibrateRig(board_, views_.cameras); });
  EXPECT_NE(message.find("camera 'cam2'"), std::string::npos) << message;
  EXPECT_NE(message.find("has 11 images but camera 'cam0' has 12"), std::string::npos) << message;
}

TEST_F(RigCalibrationBadInputTest, BoardNeverFoundNamesTheImages) {
  for (auto& seen : views_.cameras[1].observations) seen.reset();
  const std::string message = BadInputMessage([&] { CalibrateRig(board_, views_.cameras); });
  EXPECT_NE(message.find("camera 'cam1'"), std::string::npos) << message;
  EXPECT_NE(message.find("never found"), std::string::npos) << message;
  EXPECT_NE(message.find("cam1/0.png, cam1/1.png"), std::string::npos) << message;
}

TEST_F(RigCalibrationBadInputTest, FewerThanFiveSharedViews) {
  // Cameras 0 and 1 see the board in views 0-3 only: every pair shares 4 views.
  for (int t = 4; t < 12; ++t) {
    views_.cameras[0].observations[t].reset();
    views_.cameras[1].observations[t].reset();
  }
  const std::string message = BadInputMessage([&] { CalibrateRig(board_, views_.cameras); });
  EXPECT_NE(message.find("share only 4 views"), std::string::npos) << message;
}

TEST_F(RigCalibrationBadInputTest, CameraSharingNoViewIsNamed) {
  // Camera 2 sees views 6-11 only, which no other camera sees.
  for (int t = 0; t < 12; ++t) {
    if (t < 6) {
      views_.cameras[2].observations[t].reset();
    } else {
      views_.cameras[0].observations[t].reset();
      views_.cameras[1].observations[t].reset();
    }
  }
  const std::string message = BadInputMessage([&] { CalibrateRig(board_, views_.cameras); });
  EXPECT_NE(message.find("camera 'cam2'"), std::string::npos) << message;
  EXPECT_NE(message.find("shares no view with any other camera"), std::string::npos) << message;
}

TEST_F(RigCalibrationBadInputTest, SingleCamera) {
  views_.cameras.resize(1);
  const std::string message = BadInputMessage([&] { CalibrateRig(board_, views_.cameras); });
  EXPECT_NE(message.find("at least two cameras"), std::string::npos) << message;
}

}  // namespace
}  // namespace facecap
