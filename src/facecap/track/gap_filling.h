#pragma once

// Optional filling of short gaps (issue 8 item 8): a marker missing for a few frames between two
// frames where it was seen gets positions interpolated in the face frame (its displacement,
// linear between the two ends) and carried into the rig frame by each frame's head pose. They
// are flagged kFilled, never passed off as measured. Off by default (max_gap_frames 0).

#include <vector>

#include "facecap/track/marker_template.h"
#include "facecap/track/tracker.h"

namespace facecap {

struct GapFillingOptions {
  int max_gap_frames = 0;  // Longest gap filled; 0 fills nothing.

  void Check() const;  // Throws facecap::Error (kBadInput) when max_gap_frames < 0.
};

// Fills, in `frames` (consecutive results of one take, as the tracker gave them), every gap of
// at most max_gap_frames frames whose frames are all labelled (a discarded frame has no pose to
// carry a position) and whose two ends hold the marker. Returns the number of samples filled.
int FillGaps(const MarkerTemplate& layout, const GapFillingOptions& options,
             std::vector<TrackedFrame>* frames);

}  // namespace facecap
