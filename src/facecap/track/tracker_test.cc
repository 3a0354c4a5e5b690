#include "facecap/track/tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "facecap/face/face_model.h"
#include "facecap/geometry/rotation.h"
#include "facecap/track/face_template.h"
#include "facecap/track/synthetic_take.h"

namespace facecap {
namespace {

constexpr double kFps = 30.0;

struct TakeResult {
  std::vector<TrackedFrame> frames;
  std::vector<ScriptedFrame> truth;
  int wrong_labels = 0;  // Labelled with a point that is not the marker's own.
  int labels_off = 0;    // Labelled more than 1.5 mm from the truth marker.
  int labelled_samples = 0;
  int hidden_but_labelled = 0;
  double rotation_error_sq_deg = 0.0;
  double translation_error_sq_mm = 0.0;
  int posed_frames = 0;

  double RotationRmsDeg() const { return std::sqrt(rotation_error_sq_deg / posed_frames); }
  double TranslationRmsMm() const { return std::sqrt(translation_error_sq_mm / posed_frames); }
};

TakeResult RunTake(Tracker& tracker, const TakeScript& script, int frame_count) {
  TakeResult take;
  for (int f = 0; f < frame_count; ++f) {
    ScriptedFrame truth = MakeScriptedFrame(tracker.layout(), script, f);
    TrackedFrame result = tracker.Track(f, f / kFps, truth.points_in_rig);
    if (result.labelled) {
      ++take.posed_frames;
      const double angle = RotationAngleBetween(result.rig_from_face.RotationQuaternion(),
                                                truth.rig_from_face.RotationQuaternion());
      take.rotation_error_sq_deg += std::pow(angle * 180 / M_PI, 2);
      take.translation_error_sq_mm +=
          (result.rig_from_face.translation - truth.rig_from_face.translation).squaredNorm();
      for (int m = 0; m < tracker.layout().size(); ++m) {
        const TrackedMarker& marker = result.markers[m];
        if (!marker.valid()) continue;
        ++take.labelled_samples;
        if (truth.hidden[m]) ++take.hidden_but_labelled;
        if (truth.marker_of_point[marker.point] != m) ++take.wrong_labels;
        if ((marker.position_in_rig - truth.truth_in_rig[m]).norm() > 1.5) ++take.labels_off;
      }
    }
    take.frames.push_back(std::move(result));
    take.truth.push_back(std::move(truth));
  }
  return take;
}

TrackerOptions Options() {
  TrackerOptions options;
  options.motion.cycle_time_s = 1.0 / kFps;
  return options;
}

void ExpectAllLabelsRight(const TakeResult& take) {
  EXPECT_EQ(take.wrong_labels, 0);
  EXPECT_EQ(take.labels_off, 0);
  EXPECT_EQ(take.hidden_but_labelled, 0);
}

// A smooth head motion: yaw, pitch and roll swinging, the head drifting.
Rigid3 SmoothPose(int frame) {
  const double s = frame / kFps;
  return HeadPose(20 * std::sin(0.8 * s), 8 * std::sin(0.6 * s), 5 * std::sin(0.5 * s),
                  {30 * std::sin(0.4 * s), 10 * std::sin(0.7 * s), 20 * std::sin(0.3 * s)});
}

TEST(TrackerTest, SmoothMotionIsServedByCaseOneAndHornIsExactWithoutNoise) {
  Tracker tracker(MakeTestTemplate(), Options());
  TakeScript script;
  script.rig_from_face = SmoothPose;
  script.expression = [](int f) { return TestExpression{0.5 - 0.5 * std::cos(f * 0.1)}; };
  const TakeResult take = RunTake(tracker, script, 60);
  ExpectAllLabelsRight(take);
  EXPECT_EQ(take.frames[0].tracking_case, TrackingCase::kInitial);
  EXPECT_EQ(tracker.summary().cases.at(1), 59);
  EXPECT_EQ(tracker.summary().missing_samples, 0);
  EXPECT_LT(take.RotationRmsDeg(), 1e-9);
  EXPECT_LT(take.TranslationRmsMm(), 1e-9);
  // Displacements are the expression's, in the face frame, exactly.
  const std::vector<Eigen::Vector3d> expected =
      ExpressionDisplacements(tracker.layout(), script.expression(59));
  for (int m = 0; m < tracker.layout().size(); ++m) {
    EXPECT_LT((take.frames[59].markers[m].displacement_in_face - expected[m]).norm(), 1e-9);
  }
}

TEST(TrackerTest, SuddenJumpIsServedByCaseTwo) {
  Tracker tracker(MakeTestTemplate(), Options());
  TakeScript script;
  script.rig_from_face = [](int f) {
    return f < 10 ? HeadPose(0, 0, 0) : HeadPose(15, -5, 0, {30, 15, -20});
  };
  script.noise_mm = 0.05;
  script.spurious_points = 2;
  const TakeResult take = RunTake(tracker, script, 15);
  ExpectAllLabelsRight(take);
  EXPECT_EQ(take.frames[10].tracking_case, TrackingCase::kCongruentTriangle)
      << take.frames[10].message;
  EXPECT_NE(take.frames[10].message.find("case 1: match count"), std::string::npos);
  EXPECT_EQ(take.frames[10].CountState(TrackedMarkerState::kMissing), 0);
  EXPECT_EQ(take.frames[11].tracking_case, TrackingCase::kKinematic);
  EXPECT_EQ(tracker.summary().cases.at(2), 1);
}

// A jump seen with only three rigid markers.
TakeScript JumpWithThreeRigidMarkers(const MarkerTemplate& layout) {
  TakeScript script;
  script.rig_from_face = [](int f) {
    return f < 10 ? HeadPose(0, 0, 0) : HeadPose(-12, 6, 3, {-25, 10, 15});
  };
  script.noise_mm = 0.05;
  const std::vector<int> rigid = layout.RigidIndices();
  script.hidden = [rigid](int m, int f) {
    return f == 10 && (m == rigid[1] || m == rigid[2] || m == rigid[4] || m == rigid[5]);
  };
  return script;
}

// The same jump with the left cheek's markers turned away too: the points are a part of the face,
// whose moments are not the whole face's (the statistic method needs the same points in both
// clouds).
TakeScript JumpWithThreeRigidMarkersAndACheekAway(const MarkerTemplate& layout) {
  TakeScript script = JumpWithThreeRigidMarkers(layout);
  const auto jump_hidden = script.hidden;
  const std::vector<int> rigid = layout.RigidIndices();
  script.hidden = [jump_hidden, rigid, &layout](int m, int f) {
    const bool is_rigid = std::find(rigid.begin(), rigid.end(), m) != rigid.end();
    return jump_hidden(m, f) ||
           (f == 10 && !is_rigid && layout.markers[m].neutral_in_face.x() > 25);
  };
  return script;
}

int HiddenIn(const MarkerTemplate& layout, const TakeScript& script, int frame) {
  int hidden = 0;
  for (int m = 0; m < layout.size(); ++m) hidden += script.hidden(m, frame) ? 1 : 0;
  return hidden;
}

TEST(TrackerTest, TooFewRigidMarkersForATriangleGoToTheStatisticMethod) {
  const MarkerTemplate layout = MakeTestTemplate();
  Tracker tracker(layout, Options());
  // No triangle of the three rigid markers has the support of a fourth; the statistic method,
  // Case 3, aligns the whole face's points, and serves before the triangles of every marker.
  const TakeResult take = RunTake(tracker, JumpWithThreeRigidMarkers(layout), 14);
  ExpectAllLabelsRight(take);
  EXPECT_EQ(take.frames[10].tracking_case, TrackingCase::kStatistic) << take.frames[10].message;
  EXPECT_NE(take.frames[10].message.find("case 2: rigid markers: "), std::string::npos)
      << take.frames[10].message;
  EXPECT_EQ(take.frames[10].message.find("every marker"), std::string::npos)
      << take.frames[10].message;
  EXPECT_EQ(take.frames[10].CountState(TrackedMarkerState::kMissing), 4);
  EXPECT_EQ(take.frames[11].CountState(TrackedMarkerState::kMissing), 0);
  EXPECT_EQ(tracker.summary().cases.at(3), 1);
}

TEST(TrackerTest, TooFewRigidMarkersForATriangleAreHelpedByTheWholeFace) {
  const MarkerTemplate layout = MakeTestTemplate();
  Tracker tracker(layout, Options());
  // No triangle of the three rigid markers has the support of a fourth, and the part of the face
  // seen misleads the statistic method; the triangles of every marker, where it is predicted,
  // have the support (NOTES.md 4.2).
  const TakeScript script = JumpWithThreeRigidMarkersAndACheekAway(layout);
  const TakeResult take = RunTake(tracker, script, 14);
  ExpectAllLabelsRight(take);
  EXPECT_EQ(take.frames[10].tracking_case, TrackingCase::kCongruentTriangle)
      << take.frames[10].message;
  EXPECT_NE(take.frames[10].message.find("case 3: "), std::string::npos) << take.frames[10].message;
  EXPECT_EQ(take.frames[10].CountState(TrackedMarkerState::kMissing), HiddenIn(layout, script, 10));
  EXPECT_EQ(take.frames[10].rigid_markers_used, 3);
  // The hidden markers come back under their own names.
  EXPECT_EQ(take.frames[11].CountState(TrackedMarkerState::kMissing), 0);
  EXPECT_EQ(tracker.summary().cases.at(2), 1);
}

// The same jump right after two frames in which most of the face was hidden (a hand in front of
// it, a camera dark): the markers labelled in frame 9 are too few for a triangle's support to reach
// the match threshold of frame 10, where the whole face is back. Every marker where it is
// predicted, labelled in frame 9 or not, gives the triangles their support (NOTES.md 4.2).
TEST(TrackerTest, AJumpAfterMostOfTheFaceWasHiddenIsServedByCaseTwoOverEveryMarker) {
  const MarkerTemplate layout = MakeTestTemplate();
  Tracker tracker(layout, Options());
  TakeScript script = JumpWithThreeRigidMarkersAndACheekAway(layout);
  const std::vector<int> rigid = layout.RigidIndices();
  const auto jump_hidden = script.hidden;
  script.hidden = [rigid, jump_hidden](int m, int f) {
    const bool is_rigid = std::find(rigid.begin(), rigid.end(), m) != rigid.end();
    return jump_hidden(m, f) || ((f == 8 || f == 9) && !is_rigid && m % 5 != 0);
  };
  const TakeResult take = RunTake(tracker, script, 14);
  ExpectAllLabelsRight(take);
  const int labelled_in_frame_9 =
      layout.size() - take.frames[9].CountState(TrackedMarkerState::kMissing);
  EXPECT_LT(labelled_in_frame_9, take.frames[10].match_threshold);
  EXPECT_EQ(take.frames[10].tracking_case, TrackingCase::kCongruentTriangle)
      << take.frames[10].message;
  EXPECT_EQ(take.frames[10].CountState(TrackedMarkerState::kMissing), HiddenIn(layout, script, 10));
  EXPECT_EQ(tracker.summary().discarded_frames, 0);
}

// The same jump the frame after the face moved at once into a full expression (frame 9): Eq. 2
// extrapolates that step, which stops, to 2.5 times its size, and would put the markers that
// moved millimetres off, beyond the triangle search's support radius. Cases 2 and 3 register the
// markers where they were in the last labelled frame.
TEST(TrackerTest, AJumpRightAfterTheFaceMovedFastIsServedByCaseTwoFromTheLastLabelledFace) {
  const MarkerTemplate layout = MakeTestTemplate();
  Tracker tracker(layout, Options());
  TakeScript script = JumpWithThreeRigidMarkersAndACheekAway(layout);
  script.expression = [](int f) {
    TestExpression expression;
    expression.smile = expression.mouth_open = expression.brow_raise = f >= 9 ? 1.0 : 0.0;
    return expression;
  };
  const TakeResult take = RunTake(tracker, script, 14);
  EXPECT_EQ(take.wrong_labels, 0);
  EXPECT_EQ(take.frames[10].tracking_case, TrackingCase::kCongruentTriangle)
      << take.frames[10].message;
  EXPECT_EQ(tracker.summary().discarded_frames, 0);
}

// Frames 12-17 of a smooth motion with a smile coming on show two of the seven rigid markers
// and every other marker (a camera dark, the head turned from the others).
TakeScript TwoRigidMarkersForSixFrames(const MarkerTemplate& layout) {
  TakeScript script;
  script.rig_from_face = SmoothPose;
  script.expression = [](int f) {
    TestExpression expression;
    expression.smile = std::clamp((f - 8) / 12.0, 0.0, 1.0);
    return expression;
  };
  script.noise_mm = 0.05;
  const std::vector<int> rigid = layout.RigidIndices();
  script.hidden = [rigid](int m, int f) {
    return f >= 12 && f < 18 && std::find(rigid.begin() + 2, rigid.end(), m) != rigid.end();
  };
  return script;
}

TEST(TrackerTest, TwoRigidMarkersAndTheRestOfTheFaceGiveThePoseFromAllMatchedMarkers) {
  const MarkerTemplate layout = MakeTestTemplate();
  Tracker tracker(layout, Options());
  const TakeResult take = RunTake(tracker, TwoRigidMarkersForSixFrames(layout), 24);
  ExpectAllLabelsRight(take);
  EXPECT_EQ(tracker.summary().discarded_frames, 0);
  double worst_deg = 0;
  for (int f = 12; f < 18; ++f) {
    const TrackedFrame& frame = take.frames[f];
    EXPECT_EQ(frame.tracking_case, TrackingCase::kKinematic) << frame.message;
    EXPECT_NE(frame.message.find("pose from all"), std::string::npos) << frame.message;
    // The smile's change over a frame is the pose's error: a few hundredths of a degree.
    const double angle_deg =
        RotationAngleBetween(frame.rig_from_face.RotationQuaternion(),
                             take.truth[f].rig_from_face.RotationQuaternion()) *
        180 / M_PI;
    EXPECT_LT(angle_deg, 0.3) << "frame " << f;
    worst_deg = std::max(worst_deg, angle_deg);
    EXPECT_LT((frame.rig_from_face.translation - take.truth[f].rig_from_face.translation).norm(),
              0.6)
        << "frame " << f;
  }
  std::cout << "pose from all matched markers: worst rotation error " << worst_deg << " deg\n";
  // With the rigid markers back, the pose is theirs again.
  EXPECT_EQ(take.frames[18].message.find("pose from all"), std::string::npos);

  // Without the fallback those frames have no pose.
  TrackerOptions rigid_only = Options();
  rigid_only.pose_from_all_matched = false;
  Tracker strict(layout, rigid_only);
  RunTake(strict, TwoRigidMarkersForSixFrames(layout), 24);
  EXPECT_GE(strict.summary().discarded_frames, 1);
}

TEST(TrackerTest, NoCongruentTriangleWithSupportGoesToCaseThree) {
  const MarkerTemplate layout = MakeTestTemplate();
  // The three rigid markers seen are exact here, while every other marker jumps: they are to
  // pose the frame alone (with the default four, the pose comes from all matched markers, the
  // jump in it, and four more markers are missed).
  TrackerOptions options = Options();
  options.min_rigid_matches = 3;
  Tracker tracker(layout, options);
  TakeScript script = JumpWithThreeRigidMarkers(layout);
  // At the jump every other marker also lies 3.5 mm from where frame 9 predicts it, beyond the
  // triangle search's support radius (3 mm) but within the match radius (4 mm): only the
  // statistic method's pose, refined by ICP, explains the frame.
  const std::vector<int> rigid = layout.RigidIndices();
  script.extra_displacement = [rigid](int m, int f) -> Eigen::Vector3d {
    if (f != 10 || std::find(rigid.begin(), rigid.end(), m) != rigid.end()) {
      return Eigen::Vector3d::Zero();
    }
    return 3.5 * Eigen::Vector3d(std::sin(1.7 * m), std::cos(2.3 * m), std::sin(0.9 * m + 1))
                     .normalized();
  };
  const TakeResult take = RunTake(tracker, script, 14);
  ExpectAllLabelsRight(take);
  EXPECT_EQ(take.frames[10].tracking_case, TrackingCase::kStatistic) << take.frames[10].message;
  EXPECT_NE(take.frames[10].message.find("case 2: rigid markers: "), std::string::npos)
      << take.frames[10].message;
  EXPECT_EQ(take.frames[10].CountState(TrackedMarkerState::kMissing), 4);
  EXPECT_EQ(take.frames[11].CountState(TrackedMarkerState::kMissing), 0);
  EXPECT_EQ(tracker.summary().cases.at(3), 1);
}

// Frames 10-13 show only the three forehead markers of the rigid seven, one of them 3 mm off
// its place (a blurred or merged image): three points near a line leave a residual that does
// not show it, and the head would turn about the line through the other two.
TEST(TrackerTest, ThreeRigidMarkersOneOffArePosedWithTheWholeFace) {
  const MarkerTemplate layout = MakeTestTemplate();
  const std::vector<int> rigid = layout.RigidIndices();
  TakeScript script;
  script.rig_from_face = SmoothPose;
  script.noise_mm = 0.05;
  script.hidden = [rigid](int m, int f) {
    return f >= 10 && f < 14 && std::find(rigid.begin() + 3, rigid.end(), m) != rigid.end();
  };
  script.extra_displacement = [rigid](int m, int f) -> Eigen::Vector3d {
    return f >= 10 && f < 14 && m == rigid[2] ? Eigen::Vector3d(0, 0, 3) : Eigen::Vector3d::Zero();
  };
  const auto worst_rotation_deg = [&](const TakeResult& take) {
    double worst = 0;
    for (int f = 10; f < 14; ++f) {
      worst =
          std::max(worst, RotationAngleBetween(take.frames[f].rig_from_face.RotationQuaternion(),
                                               take.truth[f].rig_from_face.RotationQuaternion()) *
                              180 / M_PI);
    }
    return worst;
  };

  Tracker tracker(layout, Options());
  const TakeResult take = RunTake(tracker, script, 18);
  ExpectAllLabelsRight(take);
  EXPECT_EQ(tracker.summary().discarded_frames, 0);
  for (int f = 10; f < 14; ++f) {
    EXPECT_NE(take.frames[f].message.find("pose from all"), std::string::npos)
        << take.frames[f].message;
  }
  const double worst_deg = worst_rotation_deg(take);
  std::cout << "three rigid markers, one 3 mm off: worst rotation error " << worst_deg << " deg";
  EXPECT_LT(worst_deg, 0.3);

  // Posed by the three alone, the head turns by degrees.
  TrackerOptions three = Options();
  three.min_rigid_matches = 3;
  Tracker by_three(layout, three);
  const double three_deg = worst_rotation_deg(RunTake(by_three, script, 18));
  std::cout << " (" << three_deg << " deg from the three alone)\n";
  EXPECT_GT(three_deg, 1.0);
}

TEST(TrackerTest, DiscardsAFrameNothingExplainsThenGoesOnFromTheLastGoodState) {
  const MarkerTemplate layout = MakeTestTemplate();
  Tracker tracker(layout, Options());
  TakeScript script;
  script.rig_from_face = SmoothPose;
  script.noise_mm = 0.05;
  // Frame 12 sees only five markers.
  script.hidden = [](int m, int f) { return f == 12 && m % 10 != 0; };
  TakeResult take = RunTake(tracker, script, 12);
  EXPECT_FALSE(tracker.PredictNext().wants_full_frame);
  const TakeResult rest = [&] {
    TakeResult more = RunTake(tracker, script, 0);
    for (int f = 12; f < 20; ++f) {
      ScriptedFrame truth = MakeScriptedFrame(layout, script, f);
      more.frames.push_back(tracker.Track(f, f / kFps, truth.points_in_rig));
      more.truth.push_back(std::move(truth));
      if (f == 12) {
        const TrackerPrediction next = tracker.PredictNext();
        EXPECT_TRUE(next.wants_full_frame);
        EXPECT_FALSE(next.reason.empty());
      }
    }
    return more;
  }();
  const TrackedFrame& discarded = rest.frames[0];
  EXPECT_TRUE(discarded.discarded);
  EXPECT_FALSE(discarded.labelled);
  EXPECT_NE(discarded.message.find("frame discarded"), std::string::npos) << discarded.message;
  EXPECT_EQ(tracker.summary().discarded_frames, 1);
  for (size_t i = 1; i < rest.frames.size(); ++i) {
    const TrackedFrame& frame = rest.frames[i];
    ASSERT_TRUE(frame.labelled) << frame.message;
    for (int m = 0; m < layout.size(); ++m) {
      ASSERT_TRUE(frame.markers[m].valid());
      EXPECT_EQ(rest.truth[i].marker_of_point[frame.markers[m].point], m);
    }
  }
}

TEST(TrackerTest, InitialStageTriesTheNextFramesUntilOneCanBeLabelled) {
  Tracker tracker(MakeTestTemplate(), Options());
  TakeScript script;
  script.hidden = [](int m, int f) { return f < 3 && m % 2 == 0; };
  script.noise_mm = 0.05;
  EXPECT_TRUE(tracker.PredictNext().wants_full_frame);
  const TakeResult take = RunTake(tracker, script, 6);
  for (int f = 0; f < 3; ++f) {
    EXPECT_FALSE(take.frames[f].labelled);
    EXPECT_FALSE(take.frames[f].discarded);
    EXPECT_NE(take.frames[f].message.find("trying the next frame"), std::string::npos);
  }
  EXPECT_TRUE(take.frames[3].labelled);
  EXPECT_EQ(tracker.summary().initial_frame, 3);
  EXPECT_EQ(tracker.summary().unlabelled_frames, 3);
  ExpectAllLabelsRight(take);
}

TEST(TrackerTest, EvaluateLeavesTheStateAndPredictionsLeadTheDetector) {
  Tracker tracker(MakeTestTemplate(), Options());
  TakeScript script;
  script.rig_from_face = SmoothPose;
  RunTake(tracker, script, 10);
  const TrackerPrediction next = tracker.PredictNext();
  ASSERT_EQ(next.positions_in_rig.size(), 50u);
  const ScriptedFrame truth = MakeScriptedFrame(tracker.layout(), script, 10);
  for (int m = 0; m < 50; ++m) {
    EXPECT_LT((next.positions_in_rig[m] - truth.truth_in_rig[m]).norm(),
              0.5 * next.search_radius_mm[m]);
  }
  const TrackedFrame first = tracker.Evaluate(10, 10 / kFps, truth.points_in_rig);
  const TrackedFrame again = tracker.Evaluate(10, 10 / kFps, truth.points_in_rig);
  EXPECT_EQ(first.rig_from_face.translation, again.rig_from_face.translation);
  EXPECT_EQ(tracker.summary().frames, 10);
  tracker.Commit(first);
  EXPECT_EQ(tracker.summary().frames, 11);
  EXPECT_THROW(tracker.Evaluate(10, 10 / kFps, truth.points_in_rig), Error);
}

// A marker hidden in the last frame is searched for as far from its prediction as the recovery
// takes points for a lost marker, the others within the match gate: a window that held only the
// gate lost a mouth marker that moved while hidden, for good.
TEST(TrackerTest, AMarkerHiddenInTheLastFrameIsSearchedForWider) {
  TrackerOptions options = Options();
  options.recovery.candidate_radius_mm = 9.0;
  options.match_radius_mm = 4.0;
  Tracker tracker(MakeTestTemplate(), options);
  TakeScript script;
  script.rig_from_face = SmoothPose;
  constexpr int kHidden = 7;
  script.hidden = [](int marker, int frame) { return marker == kHidden && frame >= 8; };
  RunTake(tracker, script, 10);
  const TrackerPrediction next = tracker.PredictNext();
  ASSERT_EQ(next.search_radius_mm.size(), 50u);
  for (int m = 0; m < 50; ++m) {
    EXPECT_EQ(next.search_radius_mm[m], m == kHidden ? 9.0 : 4.0) << "marker " << m;
  }
  // Seen again, it is searched for within the gate once more.
  script.hidden = [](int, int) { return false; };
  const ScriptedFrame truth = MakeScriptedFrame(tracker.layout(), script, 10);
  ASSERT_TRUE(tracker.Track(10, 10 / kFps, truth.points_in_rig).markers[kHidden].valid());
  EXPECT_EQ(tracker.PredictNext().search_radius_mm[kHidden], 4.0);
}

// A mouth corner hidden from frame 10 moves 6 mm out while hidden, its neighbours still: the
// mean motion of its neighbours leaves its prediction where it was hidden, the face fitted to the
// markers seen (here the truth, as an exact fit gives it) puts it where it is.
TEST(TrackerTest, AHiddenMarkerIsPredictedWhereTheFittedFacePutsIt) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int corner = layout.IndexOf("mouth_corner_left");
  TakeScript script;
  script.rig_from_face = SmoothPose;
  script.hidden = [=](int m, int f) { return m == corner && f >= 10; };
  script.extra_displacement = [=](int m, int f) -> Eigen::Vector3d {
    if (m != corner) return Eigen::Vector3d::Zero();
    return Eigen::Vector3d(6, 0, 0) * std::clamp((f - 10) / 6.0, 0.0, 1.0);
  };
  Tracker fitted(layout, Options()), unfitted(layout, Options());
  for (int f = 0; f < 20; ++f) {
    const ScriptedFrame truth = MakeScriptedFrame(layout, script, f);
    ASSERT_TRUE(fitted.Track(f, f / kFps, truth.points_in_rig).labelled) << f;
    ASSERT_TRUE(unfitted.Track(f, f / kFps, truth.points_in_rig).labelled) << f;
    const Rigid3 face_from_rig = truth.rig_from_face.Inverse();
    std::vector<std::optional<Eigen::Vector3d>> displacement_in_face(layout.size());
    for (int m = 0; m < layout.size(); ++m) {
      displacement_in_face[m] = face_from_rig * truth.truth_in_rig[m] - fitted.neutral_in_face()[m];
    }
    fitted.SetFittedDisplacements(f, displacement_in_face);
    // Not the last frame: ignored.
    unfitted.SetFittedDisplacements(f - 1, displacement_in_face);
  }
  const ScriptedFrame next = MakeScriptedFrame(layout, script, 20);
  EXPECT_LT((fitted.PredictNext().positions_in_rig[corner] - next.truth_in_rig[corner]).norm(),
            0.2);
  EXPECT_GT((unfitted.PredictNext().positions_in_rig[corner] - next.truth_in_rig[corner]).norm(),
            5.0);
  // A marker seen in the last frame keeps its own motion.
  const int cheek = layout.IndexOf("cheek_middle_left");
  EXPECT_LT((fitted.PredictNext().positions_in_rig[cheek] -
             unfitted.PredictNext().positions_in_rig[cheek])
                .norm(),
            1e-9);
  EXPECT_THROW(fitted.SetFittedDisplacements(19, {}), Error);
}

// Smooth head motion, marker `hidden` unseen in frames 10-19.
TakeScript HiddenFromFrameTenToNineteen(int hidden) {
  TakeScript script;
  script.rig_from_face = SmoothPose;
  script.hidden = [=](int m, int f) { return m == hidden && f >= 10 && f < 20; };
  return script;
}

// A cheek marker hidden for ten frames, its place on the fitted faces exact but the last one
// 2 mm off (the faces fitted at a fast turn's peak miss by that much): Eq. 2 over the fitted
// faces carries that 2.5 times over, out of the gate, and the marker is found again where the
// last fitted face put it.
TEST(TrackerTest, AHiddenMarkerIsAlsoLookedForWhereTheLastFittedFacePutsIt) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int cheek = layout.IndexOf("cheek_middle_left");
  TakeScript script = HiddenFromFrameTenToNineteen(cheek);
  Tracker tracker(layout, Options());
  for (int f = 0; f < 20; ++f) {
    const ScriptedFrame truth = MakeScriptedFrame(layout, script, f);
    ASSERT_TRUE(tracker.Track(f, f / kFps, truth.points_in_rig).labelled) << f;
    const Rigid3 face_from_rig = truth.rig_from_face.Inverse();
    std::vector<std::optional<Eigen::Vector3d>> displacement_in_face(layout.size());
    for (int m = 0; m < layout.size(); ++m) {
      displacement_in_face[m] =
          face_from_rig * truth.truth_in_rig[m] - tracker.neutral_in_face()[m];
    }
    if (f == 19) *displacement_in_face[cheek] += Eigen::Vector3d(2, 0, 0);
    tracker.SetFittedDisplacements(f, displacement_in_face);
  }
  const ScriptedFrame back = MakeScriptedFrame(layout, script, 20);
  ASSERT_GT((tracker.PredictNext().positions_in_rig[cheek] - back.truth_in_rig[cheek]).norm(),
            tracker.options().match_radius_mm);
  const TrackedFrame tracked = tracker.Track(20, 20 / kFps, back.points_in_rig);
  ASSERT_TRUE(tracked.markers[cheek].valid());
  EXPECT_LT((tracked.markers[cheek].position_in_rig - back.truth_in_rig[cheek]).norm(), 0.5);
}

// A cheek marker moves 6 mm while hidden for ten frames, its neighbours still and no fitted face
// given: its prediction stays where it was hidden, beyond the gate when it comes back, and its
// point is the only one near that prediction. It takes that point while the head turns slower
// than the limit, and not above it (in a fast turn the points are the pieces of streaks).
TEST(TrackerTest, ALostMarkerTakesTheOnlyPointNearItsPredictionWhileTheHeadTurnsSlowly) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int cheek = layout.IndexOf("cheek_middle_left");
  TakeScript script = HiddenFromFrameTenToNineteen(cheek);
  script.extra_displacement = [=](int m, int f) -> Eigen::Vector3d {
    if (m != cheek) return Eigen::Vector3d::Zero();
    return Eigen::Vector3d(6, 0, 0) * std::clamp((f - 10) / 6.0, 0.0, 1.0);
  };
  const Eigen::Matrix3d turn = SmoothPose(19).rotation * SmoothPose(18).rotation.transpose();
  const double turn_deg_per_s = Eigen::AngleAxisd(turn).angle() * 180 / M_PI * kFps;
  ASSERT_GT(turn_deg_per_s, 1.0);
  for (const double limit : {2 * turn_deg_per_s, 0.5 * turn_deg_per_s, 0.0}) {
    TrackerOptions options = Options();
    options.lone_point_max_turn_deg_per_s = limit;
    Tracker tracker(layout, options);
    for (int f = 0; f < 20; ++f) {
      const ScriptedFrame truth = MakeScriptedFrame(layout, script, f);
      ASSERT_TRUE(tracker.Track(f, f / kFps, truth.points_in_rig).labelled) << f;
    }
    const ScriptedFrame back = MakeScriptedFrame(layout, script, 20);
    const double miss_mm =
        (tracker.PredictNext().positions_in_rig[cheek] - back.truth_in_rig[cheek]).norm();
    ASSERT_GT(miss_mm, options.match_radius_mm);
    ASSERT_LT(miss_mm, options.recovery.candidate_radius_mm);
    const TrackedMarker tracked = tracker.Track(20, 20 / kFps, back.points_in_rig).markers[cheek];
    if (limit > turn_deg_per_s) {
      ASSERT_TRUE(tracked.valid()) << limit;
      EXPECT_LT((tracked.position_in_rig - back.truth_in_rig[cheek]).norm(), 0.5);
    } else {
      EXPECT_FALSE(tracked.valid()) << limit;
    }
  }
  TrackerOptions negative = Options();
  negative.lone_point_max_turn_deg_per_s = -1;
  EXPECT_THROW(Tracker(layout, negative), Error);
}

// A scripted 300-frame take: head rotations up to 35 degrees, 60 mm translations, a fast turn
// at 250 deg/s, talking, smiling, brows and blinks, 0.1 mm noise, markers hidden for 5-20
// frames, spurious points.
TakeScript StressScript(const MarkerTemplate& layout) {
  TakeScript script;
  script.rig_from_face = [](int f) {
    const double s = f / kFps;
    double yaw = 35 * std::sin(0.5 * s);
    // Frames 200-220: a fast turn, 250 deg/s over 8 frames and back over 8.
    if (f >= 200 && f < 208) yaw += 250.0 / kFps * (f - 200);
    if (f >= 208 && f < 216) yaw += 250.0 / kFps * (216 - f);
    return HeadPose(yaw, 20 * std::sin(0.37 * s), 15 * std::sin(0.29 * s),
                    {60 * std::sin(0.21 * s), 25 * std::sin(0.33 * s), 40 * std::sin(0.17 * s)});
  };
  script.expression = [](int f) {
    TestExpression e;
    e.mouth_open = f > 30 && f < 150 ? 0.5 - 0.5 * std::cos((f - 30) * 0.35) : 0.0;
    e.smile = f > 120 ? 0.5 - 0.5 * std::cos((f - 120) * 0.05) : 0.0;
    e.brow_raise = 0.5 - 0.5 * std::cos(f * 0.07);
    // Blinks of 5 frames (about 170 ms).
    const int phase = f % 60;
    const double blink = phase >= 40 && phase < 45 ? std::sin((phase - 39) * M_PI / 6) : 0.0;
    e.blink_left = blink;
    e.blink_right = blink;
    return e;
  };
  script.noise_mm = 0.1;
  script.spurious_points = 3;
  const int cheek = layout.IndexOf("cheek_middle_left");
  const int brow = layout.IndexOf("brow_outer_right");
  const int chin = layout.IndexOf("chin_centre");
  const int temple = layout.IndexOf("temple_left");
  script.hidden = [=](int m, int f) {
    return (m == cheek && f >= 50 && f < 70) || (m == brow && f >= 90 && f < 95) ||
           (m == chin && f >= 130 && f < 142) || (m == temple && f >= 230 && f < 245);
  };
  script.seed = 11;
  return script;
}

// A marker that speeds up to 5 mm a frame and stops dead: Eq. 2 carries the motion on by more
// than a frame's travel, beyond the match radius of 4 mm; the marker is found where it last was
// (the second hypothesis) instead of going missing for a frame.
// The mouth corner and the nasolabial fold above it are drawn up and out by 8 mm (a smile), hidden
// from frame 20 to 49 while that fades, and seen again: both are predicted where they were, and the
// corner's gate holds the fold's point, 3.2 mm from the corner's prediction, while its own and the
// fold's lie 8 mm from theirs.
TakeResult RunFadedPairTake(const TrackerOptions& options) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int corner = layout.IndexOf("mouth_corner_left");
  const int fold = layout.IndexOf("nasolabial_lower_left");
  TakeScript script;
  script.rig_from_face = SmoothPose;
  script.noise_mm = 0.05;
  script.hidden = [=](int m, int f) { return (m == corner || m == fold) && f >= 20 && f < 50; };
  script.extra_displacement = [=](int m, int f) -> Eigen::Vector3d {
    if (m != corner && m != fold) return Eigen::Vector3d::Zero();
    // Up over frames 5-12 (after the neutral start the initial stage needs), down over 25-40.
    return Eigen::Vector3d(4, 7, 0) *
           std::clamp(std::min((f - 5) / 7.0, (40 - f) / 15.0), 0.0, 1.0);
  };
  Tracker tracker(layout, options);
  return RunTake(tracker, script, 60);
}

TEST(TrackerTest, MarkersLostTogetherComeBackUnderTheirOwnNames) {
  const TakeResult take = RunFadedPairTake(Options());
  ExpectAllLabelsRight(take);
  EXPECT_EQ(take.frames[50].CountState(TrackedMarkerState::kMissing), 0);
  // Sought one by one (an offset gate no point can meet), the corner takes the fold's point.
  TrackerOptions one_by_one = Options();
  one_by_one.lost_groups.gate_mm = 1e-9;
  EXPECT_GT(RunFadedPairTake(one_by_one).wrong_labels, 0);
}

TEST(TrackerTest, AMarkerThatStopsDeadIsFoundWhereItLastWas) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int cheek = layout.IndexOf("cheek_middle_left");
  ASSERT_GE(cheek, 0);
  Tracker tracker(layout, Options());
  TakeScript script;
  // 0, 1, 3, 6, 10, 15 mm over frames 8-13 (constant acceleration, which Eq. 2 follows), then
  // still.
  constexpr int kStop = 14;
  script.extra_displacement = [&](int m, int f) {
    const int k = std::clamp(f - 8, 0, kStop - 1 - 8);
    return Eigen::Vector3d(0, m == cheek ? 0.5 * k * (k + 1) : 0.0, 0);
  };
  const TakeResult take = RunTake(tracker, script, 20);
  ExpectAllLabelsRight(take);
  for (int f = 0; f < 20; ++f) {
    EXPECT_EQ(take.frames[f].markers[cheek].state, TrackedMarkerState::kMeasured) << "frame " << f;
  }
}

// A spurious point that stays 3.5 mm from a cheek marker (a lit fold beside it), and one frame in
// which the marker is measured 1.5 mm towards it: Eq. 2 then predicts the marker nearer the
// spurious point than its own. The spurious point, left over in the frames before, is expected
// again as a distractor and keeps it; the marker keeps its own point.
TEST(TrackerTest, ASpuriousPointBesideAMarkerStaysADistractor) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int cheek = layout.IndexOf("cheek_middle_left");
  ASSERT_GE(cheek, 0);
  const Eigen::Vector3d toward_spurious_in_face = Eigen::Vector3d::UnitX();
  constexpr int kSpike = 10;
  TakeScript script;
  script.extra_displacement = [&](int m, int f) {
    return (m == cheek && f == kSpike ? 1.5 : 0.0) * toward_spurious_in_face;
  };
  const auto run = [&](double distractor_radius_mm) {
    TrackerOptions options = Options();
    options.distractor_radius_mm = distractor_radius_mm;
    Tracker tracker(layout, options);
    int wrong = 0;
    for (int f = 0; f < 20; ++f) {
      ScriptedFrame frame = MakeScriptedFrame(layout, script, f);
      frame.points_in_rig.push_back(frame.rig_from_face * (layout.markers[cheek].neutral_in_face +
                                                           3.5 * toward_spurious_in_face));
      frame.marker_of_point.push_back(-1);
      const TrackedFrame result = tracker.Track(f, f / kFps, frame.points_in_rig);
      const TrackedMarker& marker = result.markers[cheek];
      if (marker.valid() && frame.marker_of_point[marker.point] != cheek) ++wrong;
    }
    return wrong;
  };
  EXPECT_EQ(run(2.0), 0);
  // Without distractors the spurious point takes the marker's identity after the spike: the
  // case this guards against.
  EXPECT_GT(run(0.0), 0);
}

// An eye corner hidden for six frames, with a spurious point 7 mm from it: the corner is
// reported missing, not recovered onto that point (the lids' 9 mm candidate radius would take
// it), and is measured again when it reappears.
TEST(TrackerTest, AHiddenEyeCornerIsNotRecoveredOntoASpuriousPointBesideIt) {
  const MarkerTemplate layout = MakeTestTemplate();
  const std::optional<EyeMarkers> eye = layout.Eye(Side::kLeft);
  ASSERT_TRUE(eye.has_value());
  const int corner = eye->inner_canthus;
  Tracker tracker(layout, Options());
  TakeScript script;
  script.hidden = [&](int m, int f) { return m == corner && f >= 10 && f < 16; };
  for (int f = 0; f < 20; ++f) {
    ScriptedFrame frame = MakeScriptedFrame(layout, script, f);
    frame.points_in_rig.push_back(frame.rig_from_face * (layout.markers[corner].neutral_in_face +
                                                         Eigen::Vector3d(0, -7.0, 0)));
    const TrackedFrame result = tracker.Track(f, f / kFps, frame.points_in_rig);
    const TrackedMarker& marker = result.markers[corner];
    if (script.hidden(corner, f)) {
      EXPECT_EQ(marker.state, TrackedMarkerState::kMissing) << "frame " << f;
    } else {
      EXPECT_EQ(marker.state, TrackedMarkerState::kMeasured) << "frame " << f;
      EXPECT_LT((marker.position_in_rig - frame.truth_in_rig[corner]).norm(), 1e-9);
    }
  }
}

TEST(TrackerTest, IdentitiesNeverSwapOverAScriptedTakeAndGapsAreReportedMissing) {
  const MarkerTemplate layout = MakeTestTemplate();
  Tracker tracker(layout, Options());
  const TakeScript script = StressScript(layout);
  const TakeResult take = RunTake(tracker, script, 300);
  ExpectAllLabelsRight(take);
  const TrackingSummary& summary = tracker.summary();
  EXPECT_EQ(summary.discarded_frames, 0);
  EXPECT_EQ(summary.initial_frame, 0);
  EXPECT_GT(summary.cases.at(2), 0);  // The fast turn's onset and stop.
  EXPECT_LT(take.RotationRmsDeg(), 0.12);
  EXPECT_LT(take.TranslationRmsMm(), 0.15);
  // Hidden markers are missing, and each is back in the frame it reappears.
  int missing = 0;
  for (int f = 0; f < 300; ++f) {
    for (int m = 0; m < layout.size(); ++m) {
      if (take.truth[f].hidden[m]) {
        EXPECT_EQ(take.frames[f].markers[m].state, TrackedMarkerState::kMissing);
        ++missing;
      } else if (f > 0 && take.truth[f - 1].hidden[m]) {
        EXPECT_TRUE(take.frames[f].markers[m].valid()) << "marker " << m << " frame " << f;
      }
    }
  }
  EXPECT_EQ(missing, 20 + 5 + 12 + 15);
  EXPECT_EQ(take.labelled_samples, 300 * 50 - missing - summary.missing_samples + missing);
  std::printf(
      "scripted 300-frame take: %d labelled samples, %d wrong, rotation RMS %.4f deg, "
      "translation RMS %.4f mm, cases 1/2/3 = %d/%d/%d, recoveries eye %d mouth %d, "
      "missing samples %lld\n",
      take.labelled_samples, take.wrong_labels, take.RotationRmsDeg(), take.TranslationRmsMm(),
      summary.cases.at(1), summary.cases.at(2), summary.cases.at(3), summary.recoveries.at("eye"),
      summary.recoveries.at("mouth"), static_cast<long long>(summary.missing_samples));
}

TEST(TrackerTest, TracksTheDefaultFaceModelsLayoutThroughTheScriptedTake) {
  const MarkerTemplate layout = MarkerTemplateFromFaceModel(DefaultFaceModel());
  Tracker tracker(layout, Options());
  TakeScript script = StressScript(layout);
  const std::vector<int> rigid = layout.RigidIndices();
  script.hidden = [&](int m, int f) {
    return (m == rigid[0] && f >= 40 && f < 55) || (m == 3 && f >= 100 && f < 108);
  };
  const TakeResult take = RunTake(tracker, script, 300);
  ExpectAllLabelsRight(take);
  EXPECT_EQ(tracker.summary().discarded_frames, 0);
  EXPECT_LT(take.RotationRmsDeg(), 0.12);
  EXPECT_LT(take.TranslationRmsMm(), 0.15);
  std::printf(
      "default face layout (%d markers), 300 frames: %d labelled samples, %d wrong, rotation RMS "
      "%.4f deg, translation RMS %.4f mm, cases 1/2/3 = %d/%d/%d\n",
      layout.size(), take.labelled_samples, take.wrong_labels, take.RotationRmsDeg(),
      take.TranslationRmsMm(), tracker.summary().cases.at(1), tracker.summary().cases.at(2),
      tracker.summary().cases.at(3));
}

}  // namespace
}  // namespace facecap
