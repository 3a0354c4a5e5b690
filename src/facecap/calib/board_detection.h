#pragma once

// Finds a calibration board's corners in one image with sub-pixel accuracy (OpenCV).

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "facecap/calib/board.h"

namespace facecap {

// The corners of one board seen in one image: ids index BoardCornersInBoard(); pixels are where
// the (distorted) image shows them. A ChArUco board may be partly seen.
struct BoardObservation {
  std::vector<int> corner_ids;
  std::vector<Eigen::Vector2d> corners_px;

  int size() const { return static_cast<int>(corner_ids.size()); }
};

// Checkerboards: cv::findChessboardCorners + cv::cornerSubPix; the whole board or nothing, numbered
// so that the square at corner 0 is dark (the same numbering in every camera). ChArUco:
// cv::aruco::detectMarkers + interpolateCornersCharuco (sub-pixel), any corners seen.
// `image` is 8-bit grey or BGR. nullopt when the board is not found.
std::optional<BoardObservation> DetectBoard(const cv::Mat& image, const BoardSpec& spec);

}  // namespace facecap
