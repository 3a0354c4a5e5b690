#pragma once

// Planar calibration boards as the simulator prints them: a white sheet with a one-square
// margin around a checkerboard or a ChArUco pattern (cv::aruco from OpenCV contrib).
//
// Specs (--board):
//   checkerboard:COLSxROWS:SQUARE_MM   COLS x ROWS inner corners (OpenCV's patternSize), so
//                                      (COLS+1) x (ROWS+1) squares; e.g. checkerboard:9x6:25
//   charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICTIONARY   COLS x ROWS squares (cv::aruco's
//                                      CharucoBoard); DICTIONARY as DICT_4X4_50 or 4X4_50
//
// Board frame (mm, z = 0 on the board): checkerboard: origin at the first inner corner, x along
// the COLS corners, y along the ROWS, as OpenCV's calibration samples lay out object points;
// ChArUco: cv::aruco's own board coordinates (chessboardCorners, objPoints).

#include <Eigen/Core>
#include <opencv2/aruco/charuco.hpp>
#include <string>
#include <vector>

#include "facecap/calib/board.h"

namespace facecap {

class Board {
 public:
  explicit Board(const BoardSpec& spec);

  const BoardSpec& spec() const { return spec_; }
  // The corners a detector reports, in the board frame: checkerboard inner corners row by row
  // (findChessboardCorners' order up to reversal), or ChArUco chessboard corners by id.
  const std::vector<Eigen::Vector3d>& corners_in_board() const { return corners_in_board_; }
  // The sheet's outline (pattern plus margin) in the board frame: x0, y0, x1, y1.
  Eigen::Vector4d SheetBounds() const { return sheet_; }
  // Whether the pattern reads the right way round (not mirrored) seen from -z of the board
  // frame; false when seen from +z (cv::aruco may lay out y upward).
  bool front_is_negative_z() const { return front_is_negative_z_; }
  // Albedo (0..1) at a point of the board plane; 0 < returned only on the sheet, -1 off it.
  float Albedo(double x_mm, double y_mm) const {
    const int u = static_cast<int>((x_mm - sheet_[0]) * texels_per_mm_);
    const int v = static_cast<int>((y_mm - sheet_[1]) * texels_per_mm_);
    if (x_mm < sheet_[0] || y_mm < sheet_[1] || u >= texture_.cols || v >= texture_.rows) {
      return -1;
    }
    return texture_.at<uint8_t>(v, u) * (1.0f / 255.0f);
  }
  // The texture (8-bit albedo), texel (0, 0) at the sheet's (x0, y0).
  const cv::Mat& texture() const { return texture_; }
  cv::Ptr<cv::aruco::CharucoBoard> charuco() const { return charuco_; }

 private:
  BoardSpec spec_;
  std::vector<Eigen::Vector3d> corners_in_board_;
  Eigen::Vector4d sheet_;
  double texels_per_mm_ = 0;
  cv::Mat texture_;
  bool front_is_negative_z_ = true;
  cv::Ptr<cv::aruco::CharucoBoard> charuco_;
};

}  // namespace facecap
