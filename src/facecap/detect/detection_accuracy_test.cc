#include "facecap/detect/detection_accuracy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "facecap/util/error.h"

namespace facecap {
namespace {

TEST(DetectionAccuracy, CountsRecallErrorsAndFalseDetectionsOfKnownOffsets) {
  // Four markers: two fully seen (found 0.3 and 0.4 px off), one half seen (found 1 px off),
  // one visible but missed; one hidden marker with a detection on it, and a highlight far away.
  const std::vector<TruthProjection> truth = {{100, 100, 1.0, true},
                                              {200, 100, 0.97, true},
                                              {300, 100, 0.6, true},
                                              {400, 100, 1.0, true},
                                              {500, 100, 0.0, false}};
  const std::vector<DetectedPoint> detections = {
      {100.3, 100}, {200, 100.4}, {301, 100}, {500, 100}, {50, 50}};
  DetectionAccuracyEvaluator evaluator;
  evaluator.AddImage(truth, detections);
  const DetectionAccuracy result = evaluator.Result();
  EXPECT_EQ(result.images, 1);
  EXPECT_EQ(result.visible, 4);
  EXPECT_EQ(result.visible_found, 3);
  EXPECT_DOUBLE_EQ(result.recall, 0.75);
  EXPECT_EQ(result.full_matched, 2);
  EXPECT_NEAR(result.full_rms_px, std::sqrt((0.09 + 0.16) / 2), 1e-12);
  EXPECT_NEAR(result.full_max_px, 0.4, 1e-12);
  EXPECT_EQ(result.partial_matched, 1);
  EXPECT_NEAR(result.partial_rms_px, 1.0, 1e-12);
  EXPECT_EQ(result.detections, 5);
  EXPECT_EQ(result.false_detections, 2);  // On the hidden marker, and the highlight.
  EXPECT_DOUBLE_EQ(result.false_per_image, 2.0);
}

TEST(DetectionAccuracy, MatchesOneToOneNearestFirst) {
  // Two detections near one marker: the nearer one matches, the other is false. Two markers
  // near one detection: the nearer marker is found, the other missed.
  DetectionAccuracyEvaluator evaluator;
  evaluator.AddImage({{10, 10, 1, true}}, {{10.5, 10}, {10.2, 10}});
  evaluator.AddImage({{10, 10, 1, true}, {12, 10, 1, true}}, {{11.2, 10}});
  const DetectionAccuracy result = evaluator.Result();
  EXPECT_EQ(result.images, 2);
  EXPECT_EQ(result.visible, 3);
  EXPECT_EQ(result.visible_found, 2);
  EXPECT_EQ(result.false_detections, 1);
  EXPECT_NEAR(result.full_rms_px, std::sqrt((0.04 + 0.64) / 2), 1e-12);
  EXPECT_DOUBLE_EQ(result.false_per_image, 0.5);
}

TEST(DetectionAccuracy, DetectionsBeyondTheRadiusAreFalse) {
  DetectionAccuracyOptions options;
  options.match_radius_px = 2;
  DetectionAccuracyEvaluator evaluator(options);
  evaluator.AddImage({{10, 10, 1, true}}, {{12.5, 10}});
  const DetectionAccuracy result = evaluator.Result();
  EXPECT_EQ(result.visible_found, 0);
  EXPECT_EQ(result.false_detections, 1);
  EXPECT_DOUBLE_EQ(result.recall, 0);
}

TEST(DetectionAccuracy, OptionsCheckNamesTheField) {
  DetectionAccuracyOptions options;
  options.match_radius_px = 0;
  try {
    options.Check();
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("match_radius_px"), std::string::npos);
  }
}

}  // namespace
}  // namespace facecap
