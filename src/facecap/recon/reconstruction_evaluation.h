#pragma once

// Reconstruction held against the truth of a simulated take (issue 7, item 5): detection ->
// reconstruction on every frame-set, the 3-D points matched to the truth markers, and the same
// triangulation run on the true correspondences as the reference for the 3-D error.
//
// Definitions (per frame, summed over the take):
//  - a detection images the truth marker whose projected centre (truth/visibility.csv, u_px and
//    v_px, with distortion) is nearest in its camera, among the markers the camera sees at all,
//    when that centre is within detection_match_px; otherwise it is spurious;
//  - a 3-D point is matched one-to-one to a truth marker: the pairs closer than point_match_mm,
//    closest first; a point matched to none is a false point;
//  - a point is a wrong correspondence when its views do not all image the same truth marker
//    (two markers, or a marker and a spurious blob);
//  - a marker counts as visible in two or more views when `visible` is 1 for two or more
//    cameras; it is reconstructed when a point is matched to it; these counts are also kept per
//    band of its second view angle, the angle from face on at which the second best of the
//    cameras that see it sees it (kViewAngleBandEdgesDeg): two views are what a point needs;
//  - the reference triangulates, for every marker, the detections that image it (the one
//    nearest the projection per camera) with the same TriangulationOptions.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "facecap/camera/rig.h"
#include "facecap/camera/triangulation.h"
#include "facecap/detect/marker_detector.h"
#include "facecap/recon/reconstruction.h"

namespace facecap {

// One frame of truth/markers.csv and truth/visibility.csv.
struct FrameMarkerTruth {
  std::vector<Eigen::Vector3d> markers_in_rig;  // [marker], rig frame, mm.
  // [camera][marker]: the `visible` flag, the share of the disc seen and the projected centre
  // (distorted pixels; NaN when it does not project).
  std::vector<std::vector<char>> visible;
  std::vector<std::vector<double>> visible_fraction;
  // [camera][marker]: between the disc's normal and the line of sight, deg (0 face on).
  std::vector<std::vector<double>> view_angle_deg;
  std::vector<std::vector<Eigen::Vector2d>> centre_px;
};

struct TakeMarkerTruth {
  std::vector<std::string> marker_names;  // In the order of their first row in markers.csv.
  std::vector<FrameMarkerTruth> frames;
};

// Reads TAKE/truth/markers.csv and TAKE/truth/visibility.csv for a rig of `camera_count`
// cameras. Throws facecap::Error (kBadInput) naming the file and line for a missing file or
// column, a camera or marker out of range, or a frame that lacks a marker.
TakeMarkerTruth ReadTakeMarkerTruth(const std::filesystem::path& take, int camera_count);

struct ReconstructionEvaluationOptions {
  double detection_match_px = 2.0;
  double point_match_mm = 3.0;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

// The bands of second view angle: [0, 45), [45, 60), [60, 90] deg.
inline constexpr std::array<double, 4> kViewAngleBandEdgesDeg = {0, 45, 60, 90};
inline constexpr int kViewAngleBands = static_cast<int>(kViewAngleBandEdgesDeg.size()) - 1;

// Counts and error sums; Add() accumulates frames, the accessors give the figures.
struct ReconstructionEvaluation {
  int64_t frames = 0;
  int64_t detections = 0;
  int64_t spurious_detections = 0;
  int64_t markers_in_two_views = 0;
  int64_t markers_reconstructed = 0;  // Of markers_in_two_views.
  // The two above per band of second view angle.
  std::array<int64_t, kViewAngleBands> markers_in_two_views_by_angle{};
  std::array<int64_t, kViewAngleBands> markers_reconstructed_by_angle{};
  int64_t points = 0;
  int64_t matched_points = 0;
  int64_t false_points = 0;
  int64_t wrong_correspondences = 0;
  double squared_error_sum_mm2 = 0;  // Over matched points.
  int64_t reference_points = 0;
  double reference_squared_error_sum_mm2 = 0;

  void Add(const ReconstructionEvaluation& other);
  double ReconstructedFraction() const;  // markers_reconstructed / markers_in_two_views.
  double ReconstructedFractionInBand(int band) const;
  double WrongCorrespondenceFraction() const;  // wrong_correspondences / points.
  double FalsePointsPerFrame() const;
  double RmsErrorMm() const;           // Matched points against their truth marker.
  double ReferenceRmsErrorMm() const;  // The true correspondences' triangulation.
  double RmsRatio() const;             // RmsErrorMm / ReferenceRmsErrorMm.
};

// One frame: `pixels_per_camera` are the detections the reconstruction was given.
ReconstructionEvaluation EvaluateFrameReconstruction(
    const Rig& rig, std::span<const std::vector<Eigen::Vector2d>> pixels_per_camera,
    const FrameReconstruction& reconstruction, const FrameMarkerTruth& truth,
    const TriangulationOptions& triangulation, const ReconstructionEvaluationOptions& options);

struct TakeEvaluationOptions {
  MarkerDetectorOptions detector;
  // Each camera's faint-and-weak rule from its first frame (detect/take_marker_detector.h), as
  // the pipeline does.
  bool calibrate_faint_weak = true;
  ReconstructionOptions reconstruction;
  ReconstructionEvaluationOptions evaluation;
  int max_frames = 0;  // 0: every frame of the take.
  bool show_progress = false;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

// Reads the take (TakeReader), detects markers in every image, reconstructs every frame-set
// and evaluates it against truth/. Throws facecap::Error (kBadInput) for a take without truth
// or whose truth has fewer frames than the frames evaluated.
ReconstructionEvaluation EvaluateReconstructionOnTake(const std::filesystem::path& take,
                                                      const TakeEvaluationOptions& options = {});

}  // namespace facecap
