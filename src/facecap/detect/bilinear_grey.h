#pragma once

// The bilinear grey level of an 8-bit, one-channel image at a sub-pixel position (pixel centres
// at integers), clamped to the image: the detector's grey at a centroid (paper 3.2's grey-level
// check) and the rim fit's at the centroid it starts from (its samples along the rays are read
// in a batch, rim_ellipse_fit.cc).

#include <algorithm>
#include <cstdint>
#include <opencv2/core/mat.hpp>

namespace facecap {

inline double BilinearGrey(const cv::Mat& grey, double x, double y) {
  const double cx = std::clamp(x, 0.0, grey.cols - 1.0), cy = std::clamp(y, 0.0, grey.rows - 1.0);
  const int x0 = std::min(static_cast<int>(cx), grey.cols - 2 < 0 ? 0 : grey.cols - 2);
  const int y0 = std::min(static_cast<int>(cy), grey.rows - 2 < 0 ? 0 : grey.rows - 2);
  const int x1 = std::min(x0 + 1, grey.cols - 1), y1 = std::min(y0 + 1, grey.rows - 1);
  const double fx = cx - x0, fy = cy - y0;
  const double top = (1 - fx) * grey.at<uint8_t>(y0, x0) + fx * grey.at<uint8_t>(y0, x1);
  const double bottom = (1 - fx) * grey.at<uint8_t>(y1, x0) + fx * grey.at<uint8_t>(y1, x1);
  return (1 - fy) * top + fy * bottom;
}

}  // namespace facecap
