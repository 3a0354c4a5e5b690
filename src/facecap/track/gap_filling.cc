#include "facecap/track/gap_filling.h"

#include "facecap/util/error.h"

namespace facecap {

void GapFillingOptions::Check() const {
  if (max_gap_frames < 0) throw BadInput("gap filling options: max_gap_frames", "must be >= 0");
}

int FillGaps(const MarkerTemplate& layout, const GapFillingOptions& options,
             std::vector<TrackedFrame>* frames) {
  options.Check();
  if (options.max_gap_frames == 0) return 0;
  const int count = static_cast<int>(frames->size());
  int filled = 0;
  for (int m = 0; m < layout.size(); ++m) {
    const auto seen = [&](int f) {
      const TrackedFrame& frame = (*frames)[f];
      return frame.labelled && frame.markers[m].valid() &&
             frame.markers[m].state != TrackedMarkerState::kFilled;
    };
    int last_seen = -1;
    for (int f = 0; f < count; ++f) {
      if (!seen(f)) continue;
      const int gap = f - last_seen - 1;
      if (last_seen >= 0 && gap > 0 && gap <= options.max_gap_frames) {
        bool all_labelled = true;
        for (int g = last_seen + 1; g < f; ++g)
          all_labelled = all_labelled && (*frames)[g].labelled;
        if (all_labelled) {
          const Eigen::Vector3d& start = (*frames)[last_seen].markers[m].displacement_in_face;
          const Eigen::Vector3d& end = (*frames)[f].markers[m].displacement_in_face;
          for (int g = last_seen + 1; g < f; ++g) {
            const double s = static_cast<double>(g - last_seen) / (f - last_seen);
            TrackedMarker& marker = (*frames)[g].markers[m];
            marker.state = TrackedMarkerState::kFilled;
            marker.point = -1;
            marker.displacement_in_face = (1 - s) * start + s * end;
            marker.position_in_rig =
                (*frames)[g].rig_from_face *
                (layout.markers[m].neutral_in_face + marker.displacement_in_face);
            ++filled;
          }
        }
      }
      last_seen = f;
    }
  }
  return filled;
}

}  // namespace facecap
