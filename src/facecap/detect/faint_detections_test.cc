#include "facecap/detect/faint_detections.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "facecap/detect/synthetic_markers.h"
#include "facecap/detect/take_marker_detector.h"

namespace facecap {
namespace {

MarkerDetection Detection(double grey, double contrast) {
  MarkerDetection detection;
  detection.grey = grey;
  detection.contrast = contrast;
  return detection;
}

TEST(FaintDetectionsTest, RejectsOnlyWhatIsBothFaintAndWeak) {
  MarkerDetectorOptions options;
  EXPECT_FALSE(IsFaintAndWeak(Detection(10, 1), options)) << "off while weak_contrast is 0";
  options.faint_grey = 130;
  options.weak_contrast = 60;
  EXPECT_TRUE(IsFaintAndWeak(Detection(116, 45), options));
  EXPECT_FALSE(IsFaintAndWeak(Detection(150, 45), options)) << "bright: a marker at 70 deg";
  EXPECT_FALSE(IsFaintAndWeak(Detection(116, 70), options)) << "strong: a marker on dark skin";
  options.polarity = MarkerPolarity::kDark;
  options.faint_grey = 100;
  EXPECT_TRUE(IsFaintAndWeak(Detection(120, 45), options));
  EXPECT_FALSE(IsFaintAndWeak(Detection(80, 45), options));
}

TEST(FaintDetectionsTest, CalibratesFromTheMedianDetection) {
  std::vector<MarkerDetection> detections;
  for (int i = 0; i < 9; ++i) detections.push_back(Detection(180 + i, 90 + 2 * i));
  MarkerDetectorOptions options;
  CalibrateFaintWeak(detections, &options);
  EXPECT_DOUBLE_EQ(options.faint_grey, kFaintShare * 184);
  EXPECT_DOUBLE_EQ(options.weak_contrast, kWeakShare * 98);
  options.polarity = MarkerPolarity::kDark;
  for (MarkerDetection& detection : detections) detection.grey = 255 - detection.grey;
  CalibrateFaintWeak(detections, &options);
  EXPECT_DOUBLE_EQ(options.faint_grey, 255 - kFaintShare * 184);
  // Too few to say what a marker looks like: left as it was.
  MarkerDetectorOptions untouched;
  CalibrateFaintWeak(std::span(detections).first(kMinDetections - 1), &untouched);
  EXPECT_EQ(untouched.weak_contrast, 0);
}

// Twelve markers (grey 200 on skin of 80) and four blobs of lit skin (grey 120): the first
// whole image sets the rule and loses the blobs, then every later image and window does too,
// while a detector with fixed thresholds keeps them.
TEST(FaintDetectionsTest, TakeMarkerDetectorDropsLitSkinFromItsFirstImageOn) {
  std::vector<SyntheticMarker> markers =
      ScatterSyntheticMarkers(16, 640, 480, 4.5, 60, 30, 0.0, /*seed=*/3);
  ASSERT_EQ(markers.size(), 16u);
  for (SyntheticMarker& marker : markers) marker.contrast = 120;
  for (int i = 12; i < 16; ++i) markers[i].contrast = 40;
  SyntheticImageOptions image_options;
  image_options.background_grey = 80;
  image_options.gradient_x = 0;
  image_options.gradient_y = 0;
  image_options.vignetting = 0;
  const cv::Mat image = RenderSyntheticMarkers(image_options, markers);
  const auto is_blob = [&](const MarkerDetection& detection) {
    for (int i = 12; i < 16; ++i) {
      if (std::hypot(detection.x_px - markers[i].x_px, detection.y_px - markers[i].y_px) < 1.5) {
        return true;
      }
    }
    return false;
  };
  const auto count_blobs = [&](const MarkerDetectionResult& result) {
    int blobs = 0;
    for (const MarkerDetection& detection : result.detections) blobs += is_blob(detection);
    return blobs;
  };
  TakeMarkerDetector fixed(MarkerDetectorOptions{}, /*calibrate=*/false);
  EXPECT_EQ(count_blobs(fixed.Detect(image)), 4);

  TakeMarkerDetector detector(MarkerDetectorOptions{});
  const MarkerDetectionResult first = detector.Detect(image);
  EXPECT_EQ(first.detections.size(), 12u);
  EXPECT_EQ(count_blobs(first), 0);
  EXPECT_GT(detector.options().weak_contrast, 40);
  EXPECT_EQ(count_blobs(detector.Detect(image)), 0);
  std::vector<SearchWindow> windows;
  for (const SyntheticMarker& marker : markers) windows.push_back({marker.x_px, marker.y_px, 12});
  const MarkerDetectionResult windowed = detector.DetectInWindows(image, windows);
  EXPECT_EQ(windowed.detections.size(), 12u);
  EXPECT_EQ(count_blobs(windowed), 0);
}

}  // namespace
}  // namespace facecap
