#include "facecap/track/initial_labelling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "facecap/face/face_model.h"
#include "facecap/geometry/rotation.h"
#include "facecap/track/face_template.h"
#include "facecap/track/synthetic_take.h"

namespace facecap {
namespace {

// Every labelled point is the marker's own (the truth behind the shuffled points).
void ExpectLabelsRight(const InitialLabelling& labelling, const ScriptedFrame& frame,
                       int expected_labelled) {
  int labelled = 0;
  for (size_t m = 0; m < labelling.point_of_marker.size(); ++m) {
    const int point = labelling.point_of_marker[m];
    if (point < 0) continue;
    ++labelled;
    EXPECT_EQ(frame.marker_of_point[point], static_cast<int>(m)) << "marker " << m;
  }
  EXPECT_EQ(labelled, expected_labelled);
}

TEST(InitialLabellingTest, LabelsANeutralFaceTurnedThirtyDegreesWithMissingAndSpuriousPoints) {
  const MarkerTemplate layout = MakeTestTemplate();
  for (const Rigid3& pose : {HeadPose(30, 0, 0, {20, -10, 30}), HeadPose(-30, 10, 5),
                             HeadPose(0, -20, 15, {-40, 0, 0})}) {
    TakeScript script;
    script.rig_from_face = [&](int) { return pose; };
    script.noise_mm = 0.1;
    script.spurious_points = 3;
    script.hidden = [](int marker, int) { return marker == 12 || marker == 30; };
    const ScriptedFrame frame = MakeScriptedFrame(layout, script, 0);
    const InitialLabelling labelling = LabelInitialFrame(layout, frame.points_in_rig);
    ASSERT_TRUE(labelling.ok()) << labelling.message;
    ExpectLabelsRight(labelling, frame, layout.size() - 2);
    EXPECT_LT(labelling.rms_residual_mm, 0.3);
    // The head pose from the rigid markers, against the truth.
    EXPECT_LT(RotationAngleBetween(labelling.rig_from_face.RotationQuaternion(),
                                   pose.RotationQuaternion()) *
                  180 / M_PI,
              0.2);
    EXPECT_LT((labelling.rig_from_face.translation - pose.translation).norm(), 0.3);
  }
}

TEST(InitialLabellingTest, LabelsTheDefaultFaceModelsLayoutTurnedThirtyDegrees) {
  const MarkerTemplate layout = MarkerTemplateFromFaceModel(DefaultFaceModel());
  for (const Rigid3& pose : {HeadPose(30, 0, 0), HeadPose(-30, -10, 0, {0, 20, 40})}) {
    TakeScript script;
    script.rig_from_face = [&](int) { return pose; };
    script.noise_mm = 0.1;
    script.spurious_points = 2;
    const ScriptedFrame frame = MakeScriptedFrame(layout, script, 0);
    const InitialLabelling labelling = LabelInitialFrame(layout, frame.points_in_rig);
    ASSERT_TRUE(labelling.ok()) << labelling.message;
    ExpectLabelsRight(labelling, frame, layout.size());
  }
}

TEST(InitialLabellingTest, ACongruentTriangleLabelsWhereSpuriousPointsMoveTheMoments) {
  // The stress take's first frames: two rigid markers unseen (forehead_center, nose_bridge) and a
  // cluster of spurious points (hair) to one side move the point cloud's centroid and principal
  // axes, so that ICP from every sign choice of the statistic method settles on a wrong labelling.
  const MarkerTemplate layout = MarkerTemplateFromFaceModel(DefaultFaceModel());
  const Rigid3 pose = HeadPose(20, 5, 0, {10, 0, 20});
  TakeScript script;
  script.rig_from_face = [&](int) { return pose; };
  script.noise_mm = 0.1;
  script.spurious_points = 2;
  script.hidden = [](int marker, int) { return marker == 0 || marker == 5; };
  ScriptedFrame frame = MakeScriptedFrame(layout, script, 0);
  // Eight points on a helix above the forehead (face frame, mm), as hair would give.
  for (int i = 0; i < 8; ++i) {
    const double angle = 0.7 * i;
    frame.points_in_rig.push_back(
        pose * Eigen::Vector3d(12 * std::cos(angle), 110 + 3.0 * i, 12 * std::sin(angle)));
    frame.marker_of_point.push_back(-1);
  }
  const int shown = layout.size() - 2;

  InitialLabellingOptions statistic_only;
  statistic_only.triangle.min_side_mm = 1e6;  // No triangle is long enough: no triangle start.
  const InitialLabelling from_moments =
      LabelInitialFrame(layout, frame.points_in_rig, statistic_only);
  std::cout << "statistic only: " << from_moments.message << "\n";
  EXPECT_FALSE(from_moments.ok());

  const InitialLabelling labelling = LabelInitialFrame(layout, frame.points_in_rig);
  ASSERT_TRUE(labelling.ok()) << labelling.message;
  ExpectLabelsRight(labelling, frame, shown);
}

TEST(InitialLabellingTest, ExactWithoutNoise) {
  const MarkerTemplate layout = MakeTestTemplate();
  TakeScript script;
  script.rig_from_face = [](int) { return HeadPose(30, 0, 0); };
  const ScriptedFrame frame = MakeScriptedFrame(layout, script, 0);
  const InitialLabelling labelling = LabelInitialFrame(layout, frame.points_in_rig);
  ASSERT_TRUE(labelling.ok()) << labelling.message;
  ExpectLabelsRight(labelling, frame, layout.size());
  EXPECT_LT(labelling.rms_residual_mm, 1e-9);
  EXPECT_LT((labelling.rig_from_face.rotation - frame.rig_from_face.rotation).norm(), 1e-12);
  EXPECT_LT((labelling.rig_from_face.translation - frame.rig_from_face.translation).norm(), 1e-9);
}

TEST(InitialLabellingTest, SaysWhyAFrameCannotBeLabelled) {
  const MarkerTemplate layout = MakeTestTemplate();
  TakeScript few;
  few.hidden = [](int marker, int) { return marker % 3 == 0; };
  const InitialLabelling too_few =
      LabelInitialFrame(layout, MakeScriptedFrame(layout, few, 0).points_in_rig);
  EXPECT_EQ(too_few.status, LabellingStatus::kTooFewPoints);
  EXPECT_NE(too_few.message.find("points for 50 markers"), std::string::npos) << too_few.message;

  // A face far from neutral (mouth wide open, smiling, brows up) does not fit the template.
  TakeScript expressive;
  expressive.expression = [](int) { return TestExpression{1.0, 1.0, 1.0, 1.0, 1.0}; };
  const InitialLabelling not_neutral =
      LabelInitialFrame(layout, MakeScriptedFrame(layout, expressive, 0).points_in_rig);
  EXPECT_FALSE(not_neutral.ok());
  EXPECT_TRUE(not_neutral.status == LabellingStatus::kResidualTooLarge ||
              not_neutral.status == LabellingStatus::kTooFewLabelled)
      << not_neutral.message;
  EXPECT_FALSE(not_neutral.message.empty());
}

}  // namespace
}  // namespace facecap
