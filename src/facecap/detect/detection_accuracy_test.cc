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

TEST(DetectionAccuracy, RecallIsGivenPerBandOfViewAngle) {
  // Bands [0, 30), [30, 60), [60, 90]: two markers face on, one found; one at 45 deg, found; two
  // at 60 and 75 deg (the first on the edge, in the upper band), the second missed; one hidden.
  DetectionAccuracyOptions options;
  options.view_angle_edges_deg = {0, 30, 60, 90};
  DetectionAccuracyEvaluator evaluator(options);
  evaluator.AddImage({{10, 10, 1, true, 5},
                      {50, 10, 1, true, 20},
                      {90, 10, 1, true, 45},
                      {130, 10, 1, true, 60},
                      {170, 10, 1, true, 75},
                      {210, 10, 0, false, 80}},
                     {{10.1, 10}, {90, 10.2}, {130.3, 10}});
  const DetectionAccuracy result = evaluator.Result();
  ASSERT_EQ(result.recall_by_view_angle.size(), 3u);
  const int visible[] = {2, 1, 2}, found[] = {1, 1, 1};
  const double from[] = {0, 30, 60}, to[] = {30, 60, 90};
  for (int b = 0; b < 3; ++b) {
    const ViewAngleRecall& band = result.recall_by_view_angle[b];
    EXPECT_EQ(band.from_deg, from[b]);
    EXPECT_EQ(band.to_deg, to[b]);
    EXPECT_EQ(band.visible, visible[b]) << "band " << b;
    EXPECT_EQ(band.found, found[b]) << "band " << b;
    EXPECT_DOUBLE_EQ(band.recall, static_cast<double>(found[b]) / visible[b]);
  }
  EXPECT_EQ(result.visible, 5);
  EXPECT_EQ(result.visible_found, 3);
  EXPECT_NE(result.ToJson().find("\"recall_by_view_angle\": [{\"from_deg\": 0, \"to_deg\": 30, "
                                 "\"visible\": 2, \"found\": 1, \"recall\": 0.5}"),
            std::string::npos)
      << result.ToJson();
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
  options = {};
  options.view_angle_edges_deg = {10, 60};
  try {
    options.Check();
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("view_angle_edges_deg"), std::string::npos);
  }
}

}  // namespace
}  // namespace facecap
