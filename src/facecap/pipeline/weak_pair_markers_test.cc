#include "facecap/pipeline/weak_pair_markers.h"

#include <gtest/gtest.h>

#include <vector>

namespace facecap {
namespace {

// Three points: a pair with a weak detection, a triple with one, a pair of whole detections;
// markers measured by each, one recovered without a point and one missing.
TEST(WeakPairMarkers, LeavesOutOnlyThePairsWithAWeakDetection) {
  FrameReconstruction reconstruction;
  reconstruction.views = {{0, 0},
                          {2, 1},  // Point 0: camera 2's detection 1 is weak.
                          {0, 1},
                          {1, 0},
                          {2, 1}};         // Point 1: the same weak one, in a triple.
  reconstruction.views.push_back({0, 2});  // Point 2: two whole detections.
  reconstruction.views.push_back({1, 1});
  reconstruction.points.resize(3);
  reconstruction.points[0].first_view = 0;
  reconstruction.points[0].view_count = 2;
  reconstruction.points[1].first_view = 2;
  reconstruction.points[1].view_count = 3;
  reconstruction.points[2].first_view = 5;
  reconstruction.points[2].view_count = 2;
  const std::vector<std::vector<char>> weak = {{0, 0, 0}, {0, 0}, {0, 1}};

  std::vector<TrackedMarker> markers(5);
  markers[0].state = TrackedMarkerState::kMeasured;
  markers[0].point = 0;
  markers[1].state = TrackedMarkerState::kMeasured;
  markers[1].point = 1;
  markers[2].state = TrackedMarkerState::kMeasured;
  markers[2].point = 2;
  markers[3].state = TrackedMarkerState::kRecovered;  // On a single view's ray: no point.
  markers[3].point = -1;
  // markers[4] missing.

  const std::vector<char> left_out = WeakPairMarkers(markers, reconstruction, weak);
  EXPECT_EQ(left_out, (std::vector<char>{1, 0, 0, 0, 0}));

  // With no detection weak, none is left out.
  const std::vector<std::vector<char>> none = {{0, 0, 0}, {0, 0}, {0, 0}};
  EXPECT_EQ(WeakPairMarkers(markers, reconstruction, none), (std::vector<char>(5, 0)));
}

}  // namespace
}  // namespace facecap
