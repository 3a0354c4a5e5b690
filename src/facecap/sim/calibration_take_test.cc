#include "facecap/sim/calibration_take.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "facecap/calib/board_detection.h"
#include "facecap/camera/rig_io.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/io/csv.h"
#include "facecap/io/take_reader.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

fs::path TestDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("facecap_calibration_take_test_" + name);
  fs::remove_all(dir);
  return dir;
}

// Whether every truth corner lies `margin_px` inside the image, as the preset places the board
// for the cameras that must see it whole: the views that push the board into one camera's image
// corner are seen in part, or not at all, by the others.
bool WholeInImage(const std::vector<cv::Point2d>& corners, const Camera& camera, double margin_px) {
  for (const cv::Point2d& corner : corners) {
    if (corner.x < margin_px || corner.y < margin_px ||
        corner.x > camera.image_width - 1 - margin_px ||
        corner.y > camera.image_height - 1 - margin_px) {
      return false;
    }
  }
  return true;
}

// Truth corners of one view and camera from truth/board_corners.csv.
std::vector<cv::Point2d> TruthCorners(const CsvTable& table, int view, int camera) {
  std::vector<cv::Point2d> corners;
  const int view_column = table.Column("view"), camera_column = table.Column("camera");
  for (size_t row = 0; row < table.rows.size(); ++row) {
    if (table.Integer(row, view_column) == view && table.Integer(row, camera_column) == camera) {
      corners.emplace_back(table.Number(row, table.Column("u_px")),
                           table.Number(row, table.Column("v_px")));
    }
  }
  return corners;
}

TEST(CalibrationTakeTest, OpenCvFindsTheCheckerboardWhereverSeenWholeAtTheTruthCorners) {
  const fs::path out = TestDir("checkerboard");
  const Rig rig = MakePaperRig();
  CalibrationTakeOptions options;
  options.views = 20;
  options.show_progress = false;
  options.target_in_rig = StandardRigTargetInRig(rig);
  WriteCalibrationTake(rig, options, out);

  // The truth rig is the rig rendered, and the take reads back as a take.
  const Rig truth = ReadRig(out / "truth" / "rig.yaml");
  ASSERT_EQ(truth.size(), rig.size());
  for (int i = 0; i < rig.size(); ++i) {
    EXPECT_EQ(truth.cameras[i].fx, rig.cameras[i].fx);
    EXPECT_EQ(truth.cameras[i].distortion.k1, rig.cameras[i].distortion.k1);
    EXPECT_TRUE(truth.cameras[i].cam_from_rig.rotation == rig.cameras[i].cam_from_rig.rotation);
  }
  EXPECT_EQ(ReadCsv(out / "truth" / "board_poses.csv").rows.size(), 20u);
  TakeReader take(out);
  ASSERT_EQ(take.frame_count(), 20);
  EXPECT_FALSE(rig.cameras[0].distortion.IsZero());

  const CsvTable corners = ReadCsv(out / "truth" / "board_corners.csv");
  double worst = 0;
  int images_seen_whole = 0, images_not_found = 0;
  for (int view = 0; view < 20; ++view) {
    const std::vector<cv::Mat> images = take.ReadFrameSet(view);
    for (int camera = 0; camera < rig.size(); ++camera) {
      const std::vector<cv::Point2d> truth_corners = TruthCorners(corners, view, camera);
      if (!WholeInImage(truth_corners, rig.cameras[camera], options.image_margin_px)) continue;
      ++images_seen_whole;
      std::vector<cv::Point2f> found;
      // In a shared view (every third) every camera must find the board; a board pushed into
      // another camera's image corner is steeply tilted for this one and sometimes not found.
      if (!cv::findChessboardCorners(images[camera], cv::Size(9, 6), found,
                                     cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
        EXPECT_NE(view % 3, 0) << "view " << view << " camera " << camera;
        ++images_not_found;
        continue;
      }
      cv::cornerSubPix(images[camera], found, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
      ASSERT_EQ(truth_corners.size(), found.size());
      // findChessboardCorners may start from either end of the board.
      double forward = 0, reverse = 0;
      for (size_t i = 0; i < found.size(); ++i) {
        const cv::Point2d f(found[i].x, found[i].y);
        forward = std::max(forward, cv::norm(f - truth_corners[i]));
        reverse = std::max(reverse, cv::norm(f - truth_corners[found.size() - 1 - i]));
      }
      const double error = std::min(forward, reverse);
      EXPECT_LT(error, 0.3) << "view " << view << " camera " << camera;
      worst = std::max(worst, error);
    }
  }
  // Every camera sees the shared views (every third, 7 of 20) whole, and each of the other 13
  // views is seen whole at least by the camera whose image corner it reaches into.
  EXPECT_GE(images_seen_whole, 3 * 7 + 13);
  EXPECT_LE(images_not_found, images_seen_whole / 10);
  std::cout << "worst corner error over " << images_seen_whole << " images: " << worst << " px\n";
}

TEST(CalibrationTakeTest, OpenCvFindsTheCharucoCorners) {
  const fs::path out = TestDir("charuco");
  const Rig rig = MakePaperRig();
  CalibrationTakeOptions options;
  options.board = "charuco:7x5:30:22:DICT_4X4_50";
  options.views = 3;
  options.show_progress = false;
  options.target_in_rig = StandardRigTargetInRig(rig);
  WriteCalibrationTake(rig, options, out);

  const CsvTable corners = ReadCsv(out / "truth" / "board_corners.csv");
  const Board board(ParseBoardSpec(options.board));
  TakeReader take(out);
  for (int view = 0; view < 3; ++view) {
    const std::vector<cv::Mat> images = take.ReadFrameSet(view);
    for (int camera = 0; camera < rig.size(); ++camera) {
      const std::vector<cv::Point2d> truth_corners = TruthCorners(corners, view, camera);
      if (!WholeInImage(truth_corners, rig.cameras[camera], options.image_margin_px)) continue;
      std::vector<std::vector<cv::Point2f>> marker_corners;
      std::vector<int> marker_ids;
      cv::aruco::detectMarkers(images[camera], board.charuco()->dictionary, marker_corners,
                               marker_ids);
      // Of 17 markers: those of a board pushed into an image corner may be cut by its edges.
      ASSERT_GE(marker_ids.size(), 12u) << "view " << view << " camera " << camera;
      std::vector<cv::Point2f> found;
      std::vector<int> ids;
      cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, images[camera],
                                           board.charuco(), found, ids);
      ASSERT_GE(ids.size(), 16u) << "view " << view << " camera " << camera;
      // A 3x3 window, as ChArUco calibration uses: the markers beside a corner stay outside it
      // (interpolateCornersCharuco's own refinement window reaches them).
      cv::cornerSubPix(images[camera], found, cv::Size(3, 3), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
      for (size_t i = 0; i < ids.size(); ++i) {
        const cv::Point2d f(found[i].x, found[i].y);
        EXPECT_LT(cv::norm(f - truth_corners.at(ids[i])), 0.3)
            << "view " << view << " camera " << camera << " corner " << ids[i] << " found " << f
            << " truth " << truth_corners.at(ids[i]);
      }
    }
  }
}

TEST(CalibrationTakeTest, BadBoardSpecsAreRejected) {
  for (const char* spec : {"checkerboard:9x6", "checkerboard:9y6:25", "checkerboard:9x6:-1",
                           "chess:9x6:25", "charuco:7x5:30:40:DICT_4X4_50",
                           "charuco:7x5:30:20:DICT_9X9_50", "charuco:20x20:30:20:DICT_4X4_50"}) {
    try {
      Board board(ParseBoardSpec(spec));
      FAIL() << spec << " must be rejected";
    } catch (const Error& error) {
      EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
      EXPECT_NE(std::string(error.what()).find("--board"), std::string::npos) << error.what();
    }
  }
}

// facecap's own ChArUco detection (calib/board_detection.h) on the preset's 24 views, steep and
// turned ones among them: where a view shears the squares, a refinement window sized on their
// sides took in the markers and put corners 1-3 px off (camera 1, view 12).
TEST(CalibrationTakeTest, DetectBoardFindsTheCharucoCornersInEveryView) {
  const fs::path out = TestDir("charuco_detect");
  const Rig rig = MakePaperRig();
  CalibrationTakeOptions options;
  options.board = "charuco:7x5:30:22:DICT_4X4_50";
  options.show_progress = false;
  options.target_in_rig = StandardRigTargetInRig(rig);
  WriteCalibrationTake(rig, options, out);

  const CsvTable corners = ReadCsv(out / "truth" / "board_corners.csv");
  const BoardSpec spec = ParseBoardSpec(options.board);
  TakeReader take(out);
  double squared = 0, worst = 0;
  int found = 0;
  for (int view = 0; view < options.views; ++view) {
    const std::vector<cv::Mat> images = take.ReadFrameSet(view);
    for (int camera = 0; camera < rig.size(); ++camera) {
      const std::optional<BoardObservation> seen = DetectBoard(images[camera], spec);
      if (!seen) continue;
      const std::vector<cv::Point2d> truth_corners = TruthCorners(corners, view, camera);
      for (int i = 0; i < seen->size(); ++i) {
        const cv::Point2d& truth = truth_corners.at(seen->corner_ids[i]);
        const double error =
            std::hypot(seen->corners_px[i].x() - truth.x, seen->corners_px[i].y() - truth.y);
        EXPECT_LT(error, 0.6) << "view " << view << " camera " << camera << " corner "
                              << seen->corner_ids[i];
        squared += error * error;
        worst = std::max(worst, error);
        ++found;
      }
    }
  }
  const double rms = std::sqrt(squared / found);
  std::cout << found << " corners, RMS " << rms << " px, worst " << worst << " px\n";
  EXPECT_GE(found, 24 * 3 * 15);
  EXPECT_LT(rms, 0.15);
  fs::remove_all(out);
}

}  // namespace
}  // namespace facecap
