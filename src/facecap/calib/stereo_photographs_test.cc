// Issue 6 item 5: real JPEG photographs of a chessboard from two cameras, with real lens
// distortion and blur: OpenCV's own stereo sample (left01.jpg ... right14.jpg, 9x6 inner
// corners), shipped by Debian's opencv-doc package (scripts/install-deps.sh). facecap's RMS is
// held against cv::calibrateCamera + cv::stereoCalibrate on the same corners.

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "facecap/calib/board_detection.h"
#include "facecap/calib/rig_calibration.h"

namespace facecap {
namespace {

namespace fs = std::filesystem;

TEST(StereoPhotographsTest, MatchesOpenCvStereoCalibrationOnTheSameCorners) {
  const fs::path data(FACECAP_OPENCV_SAMPLE_DATA);
  ASSERT_TRUE(fs::exists(data / "left01.jpg"))
      << data << " lacks OpenCV's stereo sample: run scripts/install-deps.sh (opencv-doc)";
  // The sample has no pair 10.
  std::vector<std::string> names;
  for (int i = 1; i <= 14; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%02d.jpg", i);
    if (fs::exists(data / ("left" + std::string(name)))) names.push_back(name);
  }
  ASSERT_EQ(names.size(), 13u);

  const BoardSpec board = ParseBoardSpec("checkerboard:9x6:25");
  std::vector<CameraBoardViews> cameras(2);
  for (int c = 0; c < 2; ++c) {
    cameras[c].name = c == 0 ? "left" : "right";
    for (const std::string& name : names) {
      const fs::path path = data / (cameras[c].name + name);
      const cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(image.empty()) << path;
      cameras[c].image_width = image.cols;
      cameras[c].image_height = image.rows;
      cameras[c].view_names.push_back(path.filename().string());
      cameras[c].observations.push_back(DetectBoard(image, board));
    }
  }
  const RigCalibration calibration = CalibrateRig(board, cameras);

  // OpenCV on the very corners facecap used, over the views both cameras used.
  const std::vector<Eigen::Vector3d> corners = BoardCornersInBoard(board);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> left_points, right_points;
  const cv::Size image_size(cameras[0].image_width, cameras[0].image_height);
  int views_in_both = 0;
  for (size_t t = 0; t < names.size(); ++t) {
    if (!calibration.rig_from_board[t]) continue;
    const auto& left_seen = cameras[0].observations[t];
    const auto& right_seen = cameras[1].observations[t];
    if (!left_seen || !right_seen) continue;
    ++views_in_both;
    object_points.emplace_back();
    left_points.emplace_back();
    right_points.emplace_back();
    for (int id = 0; id < board.CornerCount(); ++id) {
      object_points.back().emplace_back(corners[id].x(), corners[id].y(), 0.0f);
      left_points.back().emplace_back(left_seen->corners_px[id].x(), left_seen->corners_px[id].y());
      right_points.back().emplace_back(right_seen->corners_px[id].x(),
                                       right_seen->corners_px[id].y());
    }
  }
  cv::Mat k_left, d_left, k_right, d_right, rotation, translation, essential, fundamental;
  std::vector<cv::Mat> rotations, translations;
  const double left_rms = cv::calibrateCamera(object_points, left_points, image_size, k_left,
                                              d_left, rotations, translations);
  const double right_rms = cv::calibrateCamera(object_points, right_points, image_size, k_right,
                                               d_right, rotations, translations);
  const double stereo_rms = cv::stereoCalibrate(
      object_points, left_points, right_points, k_left, d_left, k_right, d_right, image_size,
      rotation, translation, essential, fundamental, cv::CALIB_USE_INTRINSIC_GUESS,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));

  std::cout << "views in both cameras " << views_in_both << "; OpenCV calibrateCamera rms "
            << left_rms << " / " << right_rms << " px, stereoCalibrate rms " << stereo_rms
            << " px, baseline " << cv::norm(translation) << " mm; facecap rms "
            << calibration.rms_px << " px (" << calibration.cameras[0].rms_px << " / "
            << calibration.cameras[1].rms_px << "), baseline " << calibration.rig.BaselineMm(0, 1)
            << " mm\n";
  for (const CameraCalibrationResult& camera : calibration.cameras) {
    std::cout << camera.name << ": k3 " << (camera.k3_estimated ? "estimated" : "held at 0")
              << ", evidence " << camera.k3_evidence << "\n";
  }

  ASSERT_GE(views_in_both, 10);
  for (const CameraCalibrationResult& camera : calibration.cameras) {
    EXPECT_EQ(camera.views_used, 13) << camera.name;
    EXPECT_EQ(camera.outlier_corners, 0) << camera.name;
  }
  // The same model and the same corners: the same least-squares minimum, within a few percent.
  EXPECT_NEAR(calibration.rms_px, stereo_rms, 0.03 * stereo_rms);
  EXPECT_LT(std::abs(calibration.rig.BaselineMm(0, 1) - cv::norm(translation)),
            0.01 * cv::norm(translation));
}

}  // namespace
}  // namespace facecap
