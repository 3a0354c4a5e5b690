#include "facecap/pipeline/weak_pair_markers.h"

namespace facecap {

std::vector<char> WeakPairMarkers(std::span<const TrackedMarker> markers,
                                  const FrameReconstruction& reconstruction,
                                  std::span<const std::vector<char>> weak_per_camera) {
  std::vector<char> weak_pair(markers.size(), 0);
  for (size_t m = 0; m < markers.size(); ++m) {
    const int point = markers[m].point;
    if (point < 0) continue;
    const std::span<const ViewRef> views = reconstruction.ViewsOf(reconstruction.points[point]);
    if (views.size() != 2) continue;
    for (const ViewRef& view : views) {
      if (weak_per_camera[view.camera][view.detection]) weak_pair[m] = 1;
    }
  }
  return weak_pair;
}

}  // namespace facecap
