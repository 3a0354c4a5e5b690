#include "facecap/detect/take_marker_detector.h"

#include "facecap/detect/faint_detections.h"

namespace facecap {

TakeMarkerDetector::TakeMarkerDetector(const MarkerDetectorOptions& options, bool calibrate)
    : detector_(options), calibrated_(!calibrate || options.weak_contrast > 0) {}

MarkerDetectionResult TakeMarkerDetector::Detect(const cv::Mat& image) {
  MarkerDetectionResult result = detector_.Detect(image);
  if (calibrated_) return result;
  MarkerDetectorOptions options = detector_.options();
  CalibrateFaintWeak(result.detections, &options);
  detector_ = MarkerDetector(options);
  std::erase_if(result.detections, [&](const MarkerDetection& detection) {
    return IsFaintAndWeak(detection, options);
  });
  calibrated_ = true;
  return result;
}

MarkerDetectionResult TakeMarkerDetector::DetectInWindows(
    const cv::Mat& image, const std::vector<SearchWindow>& windows) {
  return detector_.DetectInWindows(image, windows);
}

}  // namespace facecap
