#include "facecap/sim/calibration_take.h"

#include <gtest/gtest.h>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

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

TEST(CalibrationTakeTest, OpenCvFindsTheCheckerboardInEveryImageAtTheTruthCorners) {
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
  for (int view = 0; view < 20; ++view) {
    const std::vector<cv::Mat> images = take.ReadFrameSet(view);
    for (int camera = 0; camera < rig.size(); ++camera) {
      std::vector<cv::Point2f> found;
      ASSERT_TRUE(
          cv::findChessboardCorners(images[camera], cv::Size(9, 6), found,
                                    cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
          << "view " << view << " camera " << camera;
      cv::cornerSubPix(images[camera], found, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
      const std::vector<cv::Point2d> truth_corners = TruthCorners(corners, view, camera);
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
  std::cout << "worst corner error over 20 views x 3 cameras: " << worst << " px\n";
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
  const Board board(BoardSpec::Parse(options.board));
  TakeReader take(out);
  for (int view = 0; view < 3; ++view) {
    const std::vector<cv::Mat> images = take.ReadFrameSet(view);
    for (int camera = 0; camera < rig.size(); ++camera) {
      std::vector<std::vector<cv::Point2f>> marker_corners;
      std::vector<int> marker_ids;
      cv::aruco::detectMarkers(images[camera], board.charuco()->dictionary, marker_corners,
                               marker_ids);
      ASSERT_GE(marker_ids.size(), 15u) << "view " << view << " camera " << camera;
      std::vector<cv::Point2f> found;
      std::vector<int> ids;
      cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, images[camera],
                                           board.charuco(), found, ids);
      ASSERT_GE(ids.size(), 20u) << "view " << view << " camera " << camera;
      // A 3x3 window, as ChArUco calibration uses: the markers beside a corner stay outside it
      // (interpolateCornersCharuco's own refinement window reaches them).
      cv::cornerSubPix(images[camera], found, cv::Size(3, 3), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
      const std::vector<cv::Point2d> truth_corners = TruthCorners(corners, view, camera);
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
      Board board(BoardSpec::Parse(spec));
      FAIL() << spec << " must be rejected";
    } catch (const Error& error) {
      EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
      EXPECT_NE(std::string(error.what()).find("--board"), std::string::npos) << error.what();
    }
  }
}

}  // namespace
}  // namespace facecap
