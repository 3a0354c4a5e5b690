#include "facecap/detect/opencv_baseline.h"

#include <opencv2/imgproc.hpp>

namespace facecap {

OpenCvComposedDetector::OpenCvComposedDetector(int gradient_threshold, int min_area_px,
                                               int max_area_px)
    : gradient_threshold_(gradient_threshold),
      min_area_px_(min_area_px),
      max_area_px_(max_area_px),
      kernel_(cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3))) {}

int OpenCvComposedDetector::Detect(const cv::Mat& grey) {
  cv::Sobel(grey, gx_, CV_16S, 1, 0, 3);
  cv::Sobel(grey, gy_, CV_16S, 0, 1, 3);
  cv::convertScaleAbs(gx_, abs_x_);
  cv::convertScaleAbs(gy_, abs_y_);
  cv::add(abs_x_, abs_y_, magnitude_);  // Saturates at 255: thresholds below that are exact.
  cv::threshold(magnitude_, binary_, gradient_threshold_ - 1, 255, cv::THRESH_BINARY);
  cv::morphologyEx(binary_, closed_, cv::MORPH_CLOSE, kernel_);
  const int labels =
      cv::connectedComponentsWithStats(closed_, labels_, stats_, centroids_, 8, CV_32S);
  int kept = 0;
  for (int label = 1; label < labels; ++label) {
    const int area = stats_.at<int>(label, cv::CC_STAT_AREA);
    if (area >= min_area_px_ && area <= max_area_px_) ++kept;
  }
  return kept;
}

OpenCvSimpleBlobDetector::OpenCvSimpleBlobDetector(int min_area_px, int max_area_px) {
  cv::SimpleBlobDetector::Params params;
  params.filterByColor = true;
  params.blobColor = 255;
  params.filterByArea = true;
  params.minArea = static_cast<float>(min_area_px);
  params.maxArea = static_cast<float>(max_area_px);
  detector_ = cv::SimpleBlobDetector::create(params);
}

int OpenCvSimpleBlobDetector::Detect(const cv::Mat& grey) {
  detector_->detect(grey, keypoints_);
  return static_cast<int>(keypoints_.size());
}

}  // namespace facecap
