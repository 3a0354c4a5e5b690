#include "facecap/detect/faint_detections.h"

#include <algorithm>
#include <vector>

namespace facecap {

bool IsFaintAndWeak(const MarkerDetection& detection, const MarkerDetectorOptions& options) {
  if (!(options.weak_contrast > 0) || !(detection.contrast < options.weak_contrast)) return false;
  return options.polarity == MarkerPolarity::kBright ? detection.grey < options.faint_grey
                                                     : detection.grey > options.faint_grey;
}

namespace {

double Median(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

void CalibrateFaintWeak(std::span<const MarkerDetection> detections,
                        MarkerDetectorOptions* options) {
  if (static_cast<int>(detections.size()) < kMinDetections) return;
  std::vector<double> greys, contrasts;
  for (const MarkerDetection& detection : detections) {
    greys.push_back(detection.grey);
    contrasts.push_back(detection.contrast);
  }
  const double grey = Median(greys);
  options->faint_grey = options->polarity == MarkerPolarity::kBright
                            ? kFaintShare * grey
                            : 255.0 - kFaintShare * (255.0 - grey);
  options->weak_contrast = kWeakShare * Median(contrasts);
}

}  // namespace facecap
