#pragma once

// The speed baselines the marker detector is measured against (issue 5, item 5), side by side in
// one run: the paper's steps composed from OpenCV calls, and OpenCV's SimpleBlobDetector. Built
// as a library of its own so that bench/ and `facecap bench detect` run the same code; the
// detector itself does not depend on it.

#include <memory>
#include <opencv2/core/mat.hpp>
#include <opencv2/features2d.hpp>

namespace facecap {

// cv::Sobel x and y (CV_16S), convertScaleAbs, add, threshold, morphologyEx close (3x3),
// connectedComponentsWithStats (8-connected); keeps the components within the area bounds and
// returns how many (their centroids are OpenCV's unweighted ones). Buffers are kept across calls.
class OpenCvComposedDetector {
 public:
  OpenCvComposedDetector(int gradient_threshold, int min_area_px, int max_area_px);
  int Detect(const cv::Mat& grey);

 private:
  int gradient_threshold_, min_area_px_, max_area_px_;
  cv::Mat gx_, gy_, abs_x_, abs_y_, magnitude_, binary_, closed_, labels_, stats_, centroids_;
  cv::Mat kernel_;
};

// cv::SimpleBlobDetector for bright blobs within the area bounds (its other parameters at their
// defaults); returns the number of keypoints.
class OpenCvSimpleBlobDetector {
 public:
  OpenCvSimpleBlobDetector(int min_area_px, int max_area_px);
  int Detect(const cv::Mat& grey);

 private:
  cv::Ptr<cv::SimpleBlobDetector> detector_;
  std::vector<cv::KeyPoint> keypoints_;
};

}  // namespace facecap
