#pragma once

// Markers the tracking left missing, found again where the muscle solve's fitted face puts them
// (NOTES.md 5.1: the fit places every marker, seen or not, through the muscles the seen markers
// determine). The tracker predicts a marker lost for long, or one the initial stage could not
// label (seen then by one camera), from its last displacement and its neighbours' motion, which
// can leave it beyond the match radius while a point lies at its place: on the standard take 119
// marker-frames had a point within 1 mm of a missing marker's truth that no marker took
// (mouth_corner_right and nasolabial_lower_right for the 40 frames after they came into two
// cameras' view, 5-7 mm from their predictions), on stress seed 1 318 (nose_ala_left for 250
// frames). The fitted face puts a missing marker 0.09 mm from its truth on the standard take,
// 0.37 mm on stress seed 1 (medians); a point alone within 1.5 mm of that place, no other
// marker's, was the marker's own in all 117 and 321 such cases. But most of those markers are
// ones the seen markers do not place (a standard error of their fitted displacement above 100 mm
// per mm: the fit keeps the muscles only they tell from the frames before): taking those too
// left 3 and 9 such marker-frames, and a mouth corner so found on stress seed 3 was then carried
// through a fast turn onto the nasolabial fold's point (one identity swap). Only the markers
// the seen markers place are taken (standard error at most 10): 86 and 261 marker-frames left,
// markers re-acquired within 3 frames 51 -> 52 of 58 on the standard take and 466 -> 470 of 615
// on stress seeds 1-5, no swap; labels within 1.5 mm 99.89% on the standard take as before,
// 97.32-97.55% on the stress seeds against 97.34-97.56% (a few more samples, some a view off).
// A marker with no point at all, seen face on by one camera and too steeply by the others for
// the detector, is placed on that camera's ray at the fitted face's depth instead
// (RayPointsAtTheFittedFace; the pipeline does so only where the fit and the pose are good,
// PipelineOptions::fitted_face_ray_radius_mm): on the standard take 56 of 58 returns re-acquired
// within 3 frames against 52, on stress seeds 1-5 515 of 615 against 472.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "facecap/track/tracker.h"

namespace facecap {

// Per marker of `tracked` (in its order): the point (into points_in_rig) that a marker it left
// missing takes, or -1. A missing marker m takes point p when the seen markers place it
// (standard_error_per_mm[m], MuscleSolverMarkers::marker_standard_error_per_mm, at most
// max_standard_error), p is the only point within radius_mm of m's place on the fitted face
// (neutral_in_face[m] + the fitted displacement, 3 per marker in fitted_displacement_mm, under
// tracked.rig_from_face), no marker has taken p, and p lies within radius_mm of no other marker's
// fitted place or tracked position.
std::vector<int> PointsAtTheFittedFace(const TrackedFrame& tracked,
                                       std::span<const Eigen::Vector3d> neutral_in_face,
                                       const Eigen::VectorXd& fitted_displacement_mm,
                                       std::span<const double> standard_error_per_mm,
                                       std::span<const Eigen::Vector3d> points_in_rig,
                                       double max_standard_error, double radius_mm);

// Per marker of `tracked`: where a marker it left missing, and that no point was taken for, is
// placed on a single camera's view of it, or nullopt. A marker the second camera misses at a
// steep angle (its disc a thin, faint ellipse there) has no point, while the camera that sees it
// face on has a detection no point used: its ray (`rays`) fixes the marker across the ray, and
// the fitted face its depth along it. A missing marker m the seen markers place (as for
// PointsAtTheFittedFace) is placed at the point of a ray nearest to its fitted place, when that
// ray is the only one passing within radius_mm of it (in front of the camera), that point lies
// within radius_mm of no other marker's fitted place or tracked position, and no other marker
// lies on that ray (a tracked one, or one it would place there too).
std::vector<std::optional<Eigen::Vector3d>> RayPointsAtTheFittedFace(
    const TrackedFrame& tracked, std::span<const Eigen::Vector3d> neutral_in_face,
    const Eigen::VectorXd& fitted_displacement_mm, std::span<const double> standard_error_per_mm,
    std::span<const SingleViewRay> rays, double max_standard_error, double radius_mm);

}  // namespace facecap
