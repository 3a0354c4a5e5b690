#pragma once

// Re-acquisition of markers lost together (issue 8: identities never swap). A marker not seen in
// the last labelled frame is predicted from its neighbours' motion since it was last seen
// (tracker.h), and after a long loss that prediction can be off by more than the spacing of two
// markers: a smile that faded while the mouth corner and the nasolabial fold beside it were
// hidden leaves both predictions 7-8 mm out to the side, and the corner's gate then holds the
// fold's point, while its own lies beyond it. But markers lost together are off by nearly the
// same vector. So their points are sought as a group: the offset that brings the most of the
// group's predictions onto free points decides, and a chance match of one marker to its
// neighbour's point explains only that one. A marker that comes back alone takes a point only
// where nothing else could hold it (AssignLonePoints).

#include <Eigen/Core>
#include <span>
#include <vector>

namespace facecap {

struct LostMarkerGroupOptions {
  // An offset is tried for every free point within this distance of a lost marker's prediction
  // (mm): the recovery's candidate radius (tracker.h, RecoveryOptions).
  double search_radius_mm = 9.0;
  // The markers shifted by one offset: those predicted within this distance of the marker the
  // offset was taken from (mm); the face moves them alike.
  double group_radius_mm = 20.0;
  // A shifted prediction takes a point within this distance (mm).
  double gate_mm = 2.0;
  // An offset decides a group only when it assigns at least this many markers.
  int min_assigned = 2;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

struct LostMarkerGroups {
  // Per lost marker: 1 when an offset decided it (its point below, or none), 0 when left as in
  // `current`.
  std::vector<char> decided;
  // Per lost marker: the index of its point in the free points, or -1.
  std::vector<int> point_of_marker;
};

// Groups in turn: over all offsets (a free point minus a remaining marker's prediction, within
// search_radius_mm), the one whose gated one-to-one assignment of that marker's group assigns
// the most markers (ties: the smaller total squared distance) is the group's, its points are used
// up, and the search goes on with the markers left, until no offset assigns min_assigned. A
// group's offset decides its markers where it exposes a swap in `current` (per marker, the index
// of its point in the free points, or -1): `current` gives one of them a point the offset gives
// another; and where `current` gives none of them a point: predictions that drifted beyond the
// gates while the markers were hidden stay there until the markers are found, and their points
// lie free beside them frame after frame (stress seeds 1-5: 14-83 more samples labelled within
// 1.5 mm of the truth per take, at most 5 more farther off, no identity swaps). But where
// another offset assigns as many markers differently (a row of markers shifted by one spacing
// lines up with its neighbours' points as well as with its own), or where the offset would give a
// point that a lost marker outside the group holds, the markers stay as they were. Positions in
// any one frame (the face frame in the tracker).
LostMarkerGroups AssignLostMarkersByGroup(std::span<const Eigen::Vector3d> predicted,
                                          std::span<const Eigen::Vector3d> free_points,
                                          std::span<const int> current,
                                          const LostMarkerGroupOptions& options = {});

// Lost markers that come back alone (TrackerOptions::lone_point_max_turn_deg_per_s). Over the
// markers still missing, in turn (their predictions `missing_predicted`), each one that
// `may_take` takes the only point not `taken` within radius_mm of its prediction, where that
// point lies farther than new_point_mm from every point that no marker took in the last frame
// (`free_before`: it has just appeared, not a lost neighbour's point nor a lasting spurious one)
// and no other marker still missing is predicted within radius_mm of it (two markers lost
// together may lie one spacing off, each nearer the other's point). Returns, per missing marker,
// the index of its point in `points`, or -1. Positions in any one frame (the face frame in the
// tracker).
std::vector<int> AssignLonePoints(std::span<const Eigen::Vector3d> missing_predicted,
                                  std::span<const char> may_take,
                                  std::span<const Eigen::Vector3d> points, std::vector<char> taken,
                                  std::span<const Eigen::Vector3d> free_before, double radius_mm,
                                  double new_point_mm);

}  // namespace facecap
