#pragma once

// The tracked markers the muscle solve (NOTES.md 5.1) leaves out: those measured by a 3-D point
// of two views one of which is a weak detection, a region of fewer than
// PipelineOptions::min_paired_area_px pixels.
//
// Two views cannot see an error along their epipolar line, and a region that small is, on the
// standard take, a fragment of a marker seen 65-70 deg from face on as often as the whole
// marker: regions of the 5-6 mm markers lay 1.7 px RMS from their centres under 8 px, 1.0 px
// from 8 to 11 px, 0.3-0.4 px from 12 to 19 (the lids, 3 mm, are not in the solve). One such pair
// put brow_middle_right 2-3 mm deep of truth through frames 101-114, which the solve, for which
// that marker alone tells the lateral corrugator, read as a contraction of 0.9. A third view checks
// the fragment. The marker keeps its identity and its place in markers.csv: the tracker needs
// these points (keeping them out of the reconstruction, or the regions out of the detector, cost
// the stress take 80 and 160 identity swaps), and its position is as measured.

#include <span>
#include <vector>

#include "facecap/recon/reconstruction.h"
#include "facecap/track/tracker.h"

namespace facecap {

// Per marker (in `markers`' order): 1 when its point (TrackedMarker::point) has exactly two views
// and one of them is flagged in `weak_per_camera[camera][detection]`.
std::vector<char> WeakPairMarkers(std::span<const TrackedMarker> markers,
                                  const FrameReconstruction& reconstruction,
                                  std::span<const std::vector<char>> weak_per_camera);

}  // namespace facecap
