#include "facecap/io/marker_trajectories.h"

#include <set>

#include "facecap/util/error.h"

namespace facecap {

void MarkerTrajectories::Check(const std::string& source) const {
  if (!(rate_hz > 0)) throw BadInput(source, "the frame rate must be > 0");
  std::set<std::string> seen;
  for (const std::string& label : labels) {
    if (label.empty()) throw BadInput(source, "a marker has an empty label");
    if (!seen.insert(label).second) {
      throw BadInput(source, "marker label '" + label + "' appears twice");
    }
  }
  for (int frame = 0; frame < frame_count(); ++frame) {
    if (static_cast<int>(samples[frame].size()) != marker_count()) {
      throw BadInput(source + ": frame " + std::to_string(frame),
                     "has " + std::to_string(samples[frame].size()) + " markers, expected " +
                         std::to_string(marker_count()));
    }
    for (int marker = 0; marker < marker_count(); ++marker) {
      const MarkerSample& sample = samples[frame][marker];
      if (sample.valid && !sample.position_mm.allFinite()) {
        throw BadInput(
            source + ": frame " + std::to_string(frame) + ": marker '" + labels[marker] + "'",
            "position is not finite");
      }
    }
  }
}

}  // namespace facecap
