#pragma once

// Knowledge-based recovery of lost eye and mouth markers (paper section 4.3, NOTES.md 4.3): on
// points projected to the face frame's x-y plane, an eye's four markers form a convex quadrangle
// (canthi and lids) and the mouth's six a convex hexagon (corners and lips). When prediction
// leaves some of them unmatched, the unmatched points near the eye or mouth are candidates and
// the geometry decides which are the markers.

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>

namespace facecap {

struct RecoveryOptions {
  // A point is a candidate for a lost marker when its face-frame position lies within this
  // distance of the marker's predicted position (mm): wide enough for a blink or a mouth that
  // opens faster than Eq. 2 predicts, narrow enough to keep neighbouring markers out.
  double candidate_radius_mm = 9.0;
  // At most this many candidates per eye or mouth enter the search.
  int max_candidates = 8;
  // Mouth: the smallest angle accepted at the lip vertices (the paper's 90 degrees).
  double min_lip_angle_deg = 90.0;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

struct EyeRecovery {
  bool ok = false;
  std::string message;  // Why, when not ok.
  // Indices into the candidates of the upper and the lower lid.
  int upper_lid = -1;
  int lower_lid = -1;
};

// The eye's lids among `candidates_in_face` (found lids and unmatched points near the eye, face
// frame): the two that form with the canthi the smallest-perimeter convex quadrangle in the x-y
// plane (NOTES.md 4.3); the one with the larger y is the upper lid.
EyeRecovery RecoverEyeLids(const Eigen::Vector3d& inner_canthus_in_face,
                           const Eigen::Vector3d& outer_canthus_in_face,
                           std::span<const Eigen::Vector3d> candidates_in_face,
                           const RecoveryOptions& options = {});

struct MouthRecovery {
  bool ok = false;
  std::string message;
  // hexagon[v]: index into the candidates of the mouth marker A + v (marker_template.h).
  std::array<int, 6> hexagon = {-1, -1, -1, -1, -1, -1};
};

// The mouth among `candidates_in_face` (found mouth markers and unmatched points near the mouth,
// face frame): the six that form the largest-perimeter convex hexagon in the x-y plane whose
// angles at the lip vertices exceed min_lip_angle_deg (NOTES.md 4.3); its vertices are given
// the roles A..F by the cyclic order, among the twelve, nearest `predicted_in_face` (A..F).
MouthRecovery RecoverMouth(std::span<const Eigen::Vector3d> candidates_in_face,
                           const std::array<Eigen::Vector3d, 6>& predicted_in_face,
                           const RecoveryOptions& options = {});

}  // namespace facecap
