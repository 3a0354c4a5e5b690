#include "facecap/track/gap_filling.h"

#include <gtest/gtest.h>

#include "facecap/track/synthetic_take.h"

namespace facecap {
namespace {

struct Take {
  std::vector<TrackedFrame> frames;
  std::vector<ScriptedFrame> truth;
};

Take RunHiddenTake(const MarkerTemplate& layout, int short_marker, int long_marker) {
  TakeScript script;
  script.rig_from_face = [](int f) { return HeadPose(0.6 * f, 0.2 * f, 0, {0.4 * f, 0, 0}); };
  script.expression = [](int f) { return TestExpression{0.02 * f, 0, 0.01 * f}; };
  script.noise_mm = 0.05;
  script.hidden = [=](int m, int f) {
    return (m == short_marker && f >= 20 && f < 23) || (m == long_marker && f >= 30 && f < 40);
  };
  Tracker tracker(layout);
  Take take;
  for (int f = 0; f < 45; ++f) {
    take.truth.push_back(MakeScriptedFrame(layout, script, f));
    take.frames.push_back(tracker.Track(f, f / 30.0, take.truth.back().points_in_rig));
  }
  return take;
}

TEST(GapFillingTest, FillsShortGapsFlaggedAndLeavesLongOnesMissing) {
  const MarkerTemplate layout = MakeTestTemplate();
  const int chin = layout.IndexOf("chin_centre");
  const int cheek = layout.IndexOf("cheek_middle_left");
  Take take = RunHiddenTake(layout, chin, cheek);
  for (int f = 20; f < 23; ++f) ASSERT_FALSE(take.frames[f].markers[chin].valid());

  std::vector<TrackedFrame> untouched = take.frames;
  EXPECT_EQ(FillGaps(layout, GapFillingOptions{}, &untouched), 0);  // Off by default.

  const int filled = FillGaps(layout, GapFillingOptions{5}, &take.frames);
  EXPECT_EQ(filled, 3);
  for (int f = 20; f < 23; ++f) {
    const TrackedMarker& marker = take.frames[f].markers[chin];
    EXPECT_EQ(marker.state, TrackedMarkerState::kFilled);
    EXPECT_EQ(marker.point, -1);
    // The chin moves linearly in the face frame here: the fill follows it to the noise.
    EXPECT_LT((marker.position_in_rig - take.truth[f].truth_in_rig[chin]).norm(), 0.3);
  }
  for (int f = 30; f < 40; ++f) {
    EXPECT_EQ(take.frames[f].markers[cheek].state, TrackedMarkerState::kMissing);
  }
  EXPECT_THROW(FillGaps(layout, GapFillingOptions{-1}, &take.frames), Error);
}

}  // namespace
}  // namespace facecap
