#pragma once

// The marker detector of one camera of a take: MarkerDetector with its faint-and-weak rule
// (faint_detections.h) set from the first whole image it examines, whose detections are then
// filtered by it too. `facecap detect`, `facecap track` and the reconstruction evaluation each
// run one per camera, so that they see the same detections.

#include <vector>

#include "facecap/detect/marker_detector.h"

namespace facecap {

class TakeMarkerDetector {
 public:
  // The rule is set from the first whole image unless calibrate is false or `options` give one
  // (weak_contrast > 0); then `options` are used as given.
  explicit TakeMarkerDetector(const MarkerDetectorOptions& options, bool calibrate = true);

  MarkerDetectionResult Detect(const cv::Mat& image);
  // Before any whole image, without the rule unless the options give one.
  MarkerDetectionResult DetectInWindows(const cv::Mat& image,
                                        const std::vector<SearchWindow>& windows);

  const MarkerDetectorOptions& options() const { return detector_.options(); }

 private:
  MarkerDetector detector_;
  bool calibrated_;
};

}  // namespace facecap
