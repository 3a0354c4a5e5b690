// The knowledge-based recovery inside the tracker (NOTES.md 4.3): markers that the prediction
// misses are found among the unmatched points near the eye or the mouth by the quadrangle and
// hexagon searches, with the points shuffled and extra candidates among them.

#include <gtest/gtest.h>

#include <random>

#include "facecap/track/synthetic_take.h"
#include "facecap/track/tracker.h"

namespace facecap {
namespace {

struct Scenario {
  TakeScript script;
  // Extra points (face frame) added to frame `extra_frame`.
  std::vector<Eigen::Vector3d> extra_in_face;
  int extra_frame = 10;
};

// Runs frames 0..last and returns the last frame's result and truth.
std::pair<TrackedFrame, ScriptedFrame> RunScenario(Tracker& tracker, const Scenario& scenario,
                                                   int last) {
  std::pair<TrackedFrame, ScriptedFrame> out;
  std::mt19937 random(17);
  for (int f = 0; f <= last; ++f) {
    ScriptedFrame truth = MakeScriptedFrame(tracker.layout(), scenario.script, f);
    if (f == scenario.extra_frame) {
      for (const Eigen::Vector3d& in_face : scenario.extra_in_face) {
        const size_t at =
            std::uniform_int_distribution<size_t>(0, truth.points_in_rig.size())(random);
        truth.points_in_rig.insert(truth.points_in_rig.begin() + at, truth.rig_from_face * in_face);
        truth.marker_of_point.insert(truth.marker_of_point.begin() + at, -1);
      }
    }
    out.first = tracker.Track(f, f / 30.0, truth.points_in_rig);
    out.second = std::move(truth);
  }
  return out;
}

void ExpectEveryLabelRight(const TrackedFrame& frame, const ScriptedFrame& truth) {
  for (size_t m = 0; m < frame.markers.size(); ++m) {
    ASSERT_TRUE(frame.markers[m].valid()) << "marker " << m;
    EXPECT_EQ(truth.marker_of_point[frame.markers[m].point], static_cast<int>(m)) << "marker " << m;
  }
}

Rigid3 SlowTurn(int f) { return HeadPose(0.5 * f, 0.2 * f, 0, {0.5 * f, 0, 0}); }

TEST(TrackerRecoveryTest, LidsThatJumpPastThePredictionAreRecoveredByTheQuadrangle) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int upper = layout.IndexOf("eye_left_upper");
  const int lower = layout.IndexOf("eye_left_lower");
  Scenario scenario;
  scenario.script.rig_from_face = SlowTurn;
  scenario.script.noise_mm = 0.05;
  // In frame 10 both lids move 4.8 and 4.4 mm toward each other: beyond the 4 mm match radius.
  scenario.script.extra_displacement = [=](int m, int f) {
    if (f != 10) return Eigen::Vector3d::Zero().eval();
    if (m == upper) return Eigen::Vector3d(0, -4.8, 0);
    if (m == lower) return Eigen::Vector3d(0, 4.4, 0);
    return Eigen::Vector3d::Zero().eval();
  };
  // Two extra candidates near the eye, farther from the canthi than the lids.
  const Eigen::Vector3d upper_neutral = layout.markers[upper].neutral_in_face;
  scenario.extra_in_face = {upper_neutral + Eigen::Vector3d(7, 1, 0),
                            layout.markers[lower].neutral_in_face + Eigen::Vector3d(-6, -2, 0)};
  Tracker tracker(layout);
  const auto [frame, truth] = RunScenario(tracker, scenario, 10);
  EXPECT_EQ(frame.tracking_case, TrackingCase::kKinematic);
  ExpectEveryLabelRight(frame, truth);
  EXPECT_EQ(frame.markers[upper].state, TrackedMarkerState::kRecovered);
  EXPECT_EQ(frame.markers[lower].state, TrackedMarkerState::kRecovered);
  EXPECT_TRUE(frame.eye_recovered[0]);
  EXPECT_FALSE(frame.eye_recovered[1]);
  EXPECT_EQ(tracker.summary().recoveries.at("eye"), 1);
  // Lids 10 - 9.2 = 0.8 mm apart: closed by the paper's rule.
  ASSERT_TRUE(frame.eyes[0]);
  EXPECT_EQ(frame.eyes[0]->state, EyeState::kClosed);
  EXPECT_NEAR(frame.eyes[0]->ratio, 0.08, 0.02);
  ASSERT_TRUE(frame.eyes[1]);
  EXPECT_EQ(frame.eyes[1]->state, EyeState::kOpen);
}

TEST(TrackerRecoveryTest, ALipThatJumpsPastThePredictionIsRecoveredByTheHexagon) {
  const MarkerTemplate layout = MakeTestTemplate();
  const std::array<int, 6> hexagon = *layout.MouthHexagon();
  Scenario scenario;
  scenario.script.rig_from_face = SlowTurn;
  scenario.script.noise_mm = 0.05;
  // In frame 10 the lower lip (D, E) drops 7 mm: beyond the match radius.
  scenario.script.extra_displacement = [=](int m, int f) {
    if (f == 10 && (m == hexagon[3] || m == hexagon[4])) return Eigen::Vector3d(0, -7, 0);
    return Eigen::Vector3d::Zero().eval();
  };
  // A bright tooth between the lips, and a point beside the lower lip.
  scenario.extra_in_face = {Eigen::Vector3d(0, -62, 45), Eigen::Vector3d(2, -80, 36)};
  Tracker tracker(layout);
  const auto [frame, truth] = RunScenario(tracker, scenario, 10);
  ExpectEveryLabelRight(frame, truth);
  EXPECT_EQ(frame.markers[hexagon[3]].state, TrackedMarkerState::kRecovered);
  EXPECT_EQ(frame.markers[hexagon[4]].state, TrackedMarkerState::kRecovered);
  EXPECT_EQ(frame.markers[hexagon[0]].state, TrackedMarkerState::kMeasured);
  EXPECT_TRUE(frame.mouth_recovered);
  EXPECT_EQ(tracker.summary().recoveries.at("mouth"), 1);
}

// In frame 10 the lower lip drops 7 mm, the mouth corner is hidden, and the nasolabial fold beside
// it moves 5 mm towards it: the fold's point lies within the recovery's 9 mm of the corner's
// prediction, but nearer the fold's own. The hexagon does not take it for the corner; without a
// point for the corner there is no hexagon, and the lips stay missing rather than wrong.
TEST(TrackerRecoveryTest, APointNearerALostNeighboursPredictionIsNotTheHexagons) {
  const MarkerTemplate layout = MakeTestTemplate();
  const std::array<int, 6> hexagon = *layout.MouthHexagon();
  const int corner = layout.IndexOf("mouth_corner_left");
  const int fold = layout.IndexOf("nasolabial_lower_left");
  const Eigen::Vector3d towards_corner =
      (layout.markers[corner].neutral_in_face - layout.markers[fold].neutral_in_face).normalized();
  Scenario scenario;
  scenario.script.rig_from_face = SlowTurn;
  scenario.script.noise_mm = 0.05;
  scenario.script.hidden = [=](int m, int f) { return m == corner && f == 10; };
  scenario.script.extra_displacement = [=](int m, int f) {
    if (f == 10 && (m == hexagon[3] || m == hexagon[4])) return Eigen::Vector3d(0, -7, 0);
    if (f == 10 && m == fold) return Eigen::Vector3d(5 * towards_corner);
    return Eigen::Vector3d::Zero().eval();
  };
  Tracker tracker(layout);
  const auto [frame, truth] = RunScenario(tracker, scenario, 10);
  EXPECT_FALSE(frame.mouth_recovered);
  for (size_t m = 0; m < frame.markers.size(); ++m) {
    if (frame.markers[m].point >= 0) {
      EXPECT_EQ(truth.marker_of_point[frame.markers[m].point], static_cast<int>(m)) << m;
    }
  }
  EXPECT_FALSE(frame.markers[corner].valid());
}

TEST(TrackerRecoveryTest, AMissingLidWithoutACandidateIsReportedMissingNotInvented) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int upper = layout.IndexOf("eye_right_upper");
  Scenario scenario;
  scenario.script.rig_from_face = SlowTurn;
  scenario.script.hidden = [=](int m, int f) { return f == 10 && m == upper; };
  // A spurious point between the lid and the brow, beyond the candidate radius.
  scenario.extra_in_face = {layout.markers[upper].neutral_in_face + Eigen::Vector3d(0, 12, 0)};
  Tracker tracker(layout);
  const auto [frame, truth] = RunScenario(tracker, scenario, 10);
  EXPECT_EQ(frame.markers[upper].state, TrackedMarkerState::kMissing);
  EXPECT_FALSE(frame.eyes[1]);
  EXPECT_FALSE(frame.eye_recovered[1]);
}

// The same jump of the lids with the inner canthus hidden (a turned head hides it beside the
// nose): its prediction serves as the quadrangle's corner, and the canthus stays missing.
TEST(TrackerRecoveryTest, LidsAreRecoveredWithAHiddenCanthusAtItsPrediction) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int upper = layout.IndexOf("eye_left_upper");
  const int lower = layout.IndexOf("eye_left_lower");
  const int inner = layout.Eye(Side::kLeft)->inner_canthus;
  Scenario scenario;
  scenario.script.rig_from_face = SlowTurn;
  scenario.script.noise_mm = 0.05;
  scenario.script.hidden = [=](int m, int f) { return f >= 8 && m == inner; };
  scenario.script.extra_displacement = [=](int m, int f) {
    if (f != 10) return Eigen::Vector3d::Zero().eval();
    if (m == upper) return Eigen::Vector3d(0, -4.8, 0);
    if (m == lower) return Eigen::Vector3d(0, 4.4, 0);
    return Eigen::Vector3d::Zero().eval();
  };
  Tracker tracker(layout);
  const auto [frame, truth] = RunScenario(tracker, scenario, 10);
  EXPECT_EQ(frame.markers[inner].state, TrackedMarkerState::kMissing);
  for (const int lid : {upper, lower}) {
    ASSERT_EQ(frame.markers[lid].state, TrackedMarkerState::kRecovered) << lid;
    EXPECT_EQ(truth.marker_of_point[frame.markers[lid].point], lid);
  }
  ASSERT_TRUE(frame.eyes[0]);
  EXPECT_EQ(frame.eyes[0]->state, EyeState::kClosed);
}

// A lid no point shows (seen by one camera only) and moved 1.5 mm down its face: placed on that
// camera's ray, at the ray's crossing of the plane facing out of the face through the lid's
// neutral position; a second ray as near the prediction makes the choice ambiguous, and the lid
// stays missing.
TEST(TrackerRecoveryTest, ALidSeenByOneCameraIsPlacedOnItsRay) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int lower = layout.IndexOf("eye_left_lower");
  Scenario scenario;
  scenario.script.rig_from_face = SlowTurn;
  scenario.script.hidden = [=](int m, int f) { return f == 10 && m == lower; };
  scenario.script.extra_displacement = [=](int m, int f) {
    return f == 10 && m == lower ? Eigen::Vector3d(0, -1.5, 0) : Eigen::Vector3d::Zero().eval();
  };
  const Eigen::Vector3d camera_in_rig(-200, 100, 0);
  const auto ray_to = [&](const Eigen::Vector3d& target) {
    return SingleViewRay{camera_in_rig, (target - camera_in_rig).normalized()};
  };
  for (const bool ambiguous : {false, true}) {
    SCOPED_TRACE(ambiguous ? "two rays near the lid" : "one ray");
    Tracker tracker(layout);
    RunScenario(tracker, scenario, 9);
    const ScriptedFrame truth = MakeScriptedFrame(layout, scenario.script, 10);
    const Eigen::Vector3d lid_in_rig = truth.truth_in_rig[lower];
    // The lid's ray, and a ray through a spurious blob 10 mm away (or 1 mm away).
    std::vector<SingleViewRay> rays = {
        ray_to(lid_in_rig), ray_to(lid_in_rig + truth.rig_from_face.rotation *
                                                    Eigen::Vector3d(ambiguous ? 1.0 : 10.0, 0, 0))};
    const TrackedFrame frame = tracker.Evaluate(10, 10 / 30.0, truth.points_in_rig, rays);
    tracker.Commit(frame);
    if (ambiguous) {
      EXPECT_EQ(frame.markers[lower].state, TrackedMarkerState::kMissing);
      EXPECT_FALSE(frame.eyes[0]);
      continue;
    }
    ASSERT_EQ(frame.markers[lower].state, TrackedMarkerState::kRecovered);
    EXPECT_LT((frame.markers[lower].position_in_rig - lid_in_rig).norm(), 1e-6);
    EXPECT_TRUE(frame.eye_recovered[0]);
    ASSERT_TRUE(frame.eyes[0]);
    EXPECT_EQ(frame.eyes[0]->state, EyeState::kOpen);
  }
}

}  // namespace
}  // namespace facecap
