#pragma once

// Per-frame reconstruction of unlabelled 3-D points from every camera's detections (paper
// sections 3.3-3.4, NOTES.md, for N cameras):
//  1. consistent tuples of detections (correspondence.h), the largest first;
//  2. within one tuple size, every tuple whose detections are all still free is triangulated
//     (DLT + Gauss-Newton, retry without the worst view) and must reproject within
//     max_reprojection_px and lie inside the depth range; the tuples are then accepted in
//     increasing order of reprojection error, each detection used at most once (greedy by
//     cost: a detection with several consistent partners goes to the cheapest tuple, which
//     is where the true marker reprojects best);
//  3. the same for the next smaller size, down to pairs: the paper's "unique pairs among what
//     is left", a detection with several consistent partners again going to the cheapest
//     pair. Two views alone cannot tell apart two markers on one epipolar line: when both
//     pairings reproject within the noise, the cheaper may be the wrong one;
//  4. in a frame of at least min_points_for_isolation points, a point of two views that lies
//     farther than max_pair_isolation_mm from every other point is dropped: two markers each
//     seen by one camera alone, on each other's epipolar lines by chance, triangulate 50-600 mm
//     off the face, while a face's markers lie some 20 mm apart (in a frame of few points, a
//     fast turn's blurred peak, they lie farther apart);
//  5. detections in no accepted point are dropped (single-view detections among them).
// A tuple whose retry left out one view competes with the tuples of its new size. After the
// triples, a detection still free with two free partners that fail the pairwise test with each
// other is triangulated with both too: where two markers' images merge in one camera, the merged
// blob lies off both along its partner's epipolar line, the pair it makes reprojects exactly at the
// wrong depth, and only the third view tells; the triple either fits within
// max_reprojection_px, or its retry without the worst view gives the pair that fits.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "facecap/camera/rig.h"
#include "facecap/camera/triangulation.h"
#include "facecap/recon/correspondence.h"

namespace facecap {

struct ReconstructionOptions {
  CorrespondenceOptions correspondence;
  TriangulationOptions triangulation;
  // Step 4 (max_pair_isolation_mm 0: off, for layouts whose markers lie farther apart): on the
  // standard take it drops 12 two-view points, every one a wrong correspondence, and on the
  // stress take (seed 1) 196, with the same markers reconstructed. At 50 mm it drops 15 on the
  // standard take, but the tracker loses more markers at the stress takes' fast turns.
  double max_pair_isolation_mm = 80.0;
  int min_points_for_isolation = 20;
  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

struct ReconstructedPoint {
  Eigen::Vector3d position_in_rig = Eigen::Vector3d::Zero();
  double reprojection_rms_px = 0;
  // The detections used: FrameReconstruction::views[first_view, first_view + view_count).
  int first_view = 0;
  int view_count = 0;
};

struct ReconstructionCounts {
  int detections = 0;
  int points = 0;
  // Detections with more than one consistent partner in some other camera.
  int ambiguous_detections = 0;
  // Accepted points that won over another tuple sharing one of their detections (the cost
  // decided between several consistent partners).
  int resolved_by_cost = 0;
  // Accepted points that the retry without the worst view produced.
  int retried_without_worst_view = 0;
  // Tuples rejected (never accepted): reprojection error too large, or outside the depth range.
  int rejected_by_reprojection = 0;
  int rejected_by_depth = 0;
  // Two-view points dropped as lying far from every other point (step 4).
  int isolated_pairs = 0;
  // Detections in no point; of these, those that had no consistent partner at all.
  int dropped_detections = 0;
  int single_view_detections = 0;
};

struct FrameReconstruction {
  std::vector<ReconstructedPoint> points;
  std::vector<ViewRef> views;
  ReconstructionCounts counts;

  std::span<const ViewRef> ViewsOf(const ReconstructedPoint& point) const {
    return std::span<const ViewRef>(views).subspan(point.first_view, point.view_count);
  }
};

// Holds the rig's precomputed geometry and per-frame storage: after the first frames,
// Reconstruct allocates nothing. Not thread-safe; use one per thread.
class Reconstructor {
 public:
  // Throws facecap::Error (kBadInput) for bad options or a rig of fewer than two or more than
  // kMaxTriangulationViews cameras.
  explicit Reconstructor(const Rig& rig, const ReconstructionOptions& options = {});

  // `pixels_per_camera[c]`: the detections (distorted pixel centroids) of camera c, in rig
  // order. Overwrites `frame`, reusing its storage. Throws facecap::Error (kBadInput) naming the
  // camera and detection for malformed input.
  void Reconstruct(std::span<const std::vector<Eigen::Vector2d>> pixels_per_camera,
                   FrameReconstruction* frame);
  FrameReconstruction Reconstruct(std::span<const std::vector<Eigen::Vector2d>> pixels_per_camera);

  const Rig& rig() const { return search_.rig(); }
  const ReconstructionOptions& options() const { return options_; }

 private:
  // Triples of a free detection and two free partners that are not consistent with each other:
  // the triangulation of all three, retried without its worst view, tells which partner fits.
  void EvaluateNearTriples(ReconstructionCounts* counts);
  // Accepts the candidates of `size` in increasing cost, each detection at most once.
  void AcceptCandidates(int size, FrameReconstruction* frame);
  // Step 4: drops the isolated two-view points and frees their detections.
  void DropIsolatedPairs(FrameReconstruction* frame);
  struct Candidate {
    double cost = 0;
    Eigen::Vector3d position_in_rig;
    int first_member = 0;  // Into candidate_members_.
    int size = 0;
    bool retried = false;
  };

  // Triangulates one tuple; files the result as a candidate of its (possibly reduced) size.
  void EvaluateTuple(std::span<const int> members, ReconstructionCounts* counts);
  bool AllFree(std::span<const int> members) const;
  // True when `members` equals one of the first `retried_count` candidates of its size.
  bool IsRetriedCandidate(std::span<const int> members, size_t retried_count) const;

  ReconstructionOptions options_;
  CorrespondenceSearch search_;
  DepthAxis depth_axis_;

  // Per frame, storage reused from frame to frame.
  std::vector<CandidateTuple> tuples_;
  std::vector<std::vector<int>> tuples_by_size_;
  std::vector<std::vector<Candidate>> candidates_by_size_;
  std::vector<int> candidate_members_;
  std::vector<TriangulationView> views_;
  // Per node: the point that uses it, or -1; and the tuple size at which it was taken.
  std::vector<int> point_of_node_;
  std::vector<int> size_of_node_;
  std::vector<char> decided_by_cost_;
  std::vector<int> kept_index_;  // Per point: its index after step 4, or -1.
  std::vector<ViewRef> kept_views_;
};

}  // namespace facecap
