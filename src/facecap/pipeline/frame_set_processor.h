#pragma once

// One frame-set through the per-frame stages of DESIGN.md's data flow: marker extraction per
// camera (the whole image on the first frame and whenever the tracker asks, else windows around
// the tracker's predictions, NOTES.md 7), reconstruction, tracking (labels, pose, the three cases,
// recovery) and the expression solve. The solve also checks the tracking: a marker the fitted
// face cannot explain while it explains the rest is reported missing before the frame is
// committed, and the fitted face places the markers the frame did not see for the tracker's next
// prediction. `facecap track` feeds it decoded videos, `facecap bench` in-memory frames.

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

#include "facecap/camera/rig.h"
#include "facecap/detect/marker_detector.h"
#include "facecap/detect/take_marker_detector.h"
#include "facecap/face/face_model.h"
#include "facecap/pipeline/expression_solver.h"
#include "facecap/pipeline/head_pose_refinement.h"
#include "facecap/pipeline/hidden_marker_placement.h"
#include "facecap/pipeline/parallel_for.h"
#include "facecap/pipeline/weak_pair_markers.h"
#include "facecap/recon/reconstruction.h"
#include "facecap/track/tracker.h"

namespace facecap {

struct PipelineOptions {
  // The detector's defaults, those measured on the standard take (README, issue 5).
  MarkerDetectorOptions detector;
  // Each camera's faint-and-weak rule (detect/faint_detections.h) set from its first whole
  // image, whose detections are then filtered by it too, unless `detector` gives one; false:
  // `detector` as given.
  bool calibrate_faint_weak = true;
  ReconstructionOptions reconstruction;
  // The initial stage labels a frame when 70% of the markers have a point: on the standard
  // take the markers at the sides of the head are seen by one camera only and give no point
  // (39 points for 48 markers on its first frame, 38 of them labelled).
  TrackerOptions tracker = [] {
    TrackerOptions options;
    options.initial.min_labelled_fraction = 0.7;
    options.initial.icp.initial_gate_mm = 60.0;
    return options;
  }();
  // The tracker's head pose refined against the rigid markers' detections in every image.
  HeadPoseRefinementOptions head_pose;
  ExpressionSolverOptions solver;
  // A search window holds the tracker's match sphere projected into the image plus this margin
  // (pixels): the marker's own radius in the image and the blur around it.
  double window_margin_px = 6.0;
  // A marker measured by a 3-D point of two views one of which is a detection of fewer pixels
  // is left out of the muscle solve (weak_pair_markers.h).
  int min_paired_area_px = 12;
  // The face fitted to a frame's markers places the markers it did not see for the tracker's
  // next prediction (Tracker::SetFittedDisplacements) where its standard error there is at most
  // this (mm per mm of marker noise, MuscleSolverMarkers::marker_standard_error_per_mm): where
  // the seen markers determine the muscles that move it. Measured on the standard take, the
  // prediction of a marker lost in the last frame is 0.42 mm from the truth (median; 1.44 mm at
  // the 90th percentile) so placed with an error under 3.2, against 1.68 (13.1) mm from its
  // neighbours' motion; with an error above 10, 4-9 mm against 1.1-1.2. A marker above it is
  // placed where it was last measured, moved by the muscles determined since
  // (hidden_marker_placement.h). Infinite: every marker at the fit's own place; 0: every marker
  // moved from its last measurement.
  double max_fitted_standard_error = 3.0;
  // A marker the fitted face misses by more than this (mm), when it explains every other marker
  // within the solver's outlier_residual_mm, is reported missing and sought afresh
  // (MarkersFarFromTheFit). On stress seeds 1-5 the swapped samples went 27, 1, 0, 0, 0 -> 3, 0,
  // 0, 0, 0 (a mouth corner that followed the fold's point for 40 frames) for at most 10 samples
  // more reported missing per take; on the standard take 5 samples.
  double release_residual_mm = 4.0;
  // A marker measured by a point of two views that a fitted face explaining every other marker
  // misses by more than this (mm) is reported missing and sought afresh
  // (ExpressionSolver::UncheckedMarkersOffTheFit): one of its two detections is off along their
  // epipolar line. Nor does acquisition at the fitted face take such a point farther off. The
  // fitted face itself lies up to ~0.4 mm off the mouth's markers, so that a point reported
  // within 1 mm of it is within 1.5 mm of the marker (a right label). On the standard take, the
  // 8 labels 1.5-3.9 mm off truth (each such a point) -> 0, 24 samples of 10714 fewer reported,
  // marker RMS 0.159 -> 0.128 mm; at 1.5 mm, 2 left (1.55, 1.59 mm off). Stress seeds 1-5:
  // labels 97.6-97.7% -> 98.2-98.4%, no identity swaps, returns within 3 frames 477 -> 472 of
  // 615. 0: off.
  double release_two_view_residual_mm = 1.0;
  // A marker the frame left missing takes the point alone within fitted_face_radius_mm of its
  // place on the fitted face, where the seen markers place it (its standard error at most
  // fitted_face_max_standard_error, mm per mm of marker noise) and the point is no other
  // marker's (fitted_face_acquisition.h); a radius of 0: off. Without the limit on the standard
  // error, a radius of 2 mm took 4 points 1.6-2.1 mm from their marker's truth (one view off) on
  // stress seed 1, 1.5 mm none.
  double fitted_face_radius_mm = 1.5;
  double fitted_face_max_standard_error = 10.0;
  // A marker still missing then, and placed by the seen markers as above, is placed on the ray
  // of a detection no point used that alone passes within fitted_face_ray_radius_mm of its
  // place on the fitted face, at the ray's point nearest to it (RayPointsAtTheFittedFace),
  // flagged recovered; only in a frame whose fit misses the seen markers by at most
  // fitted_face_ray_max_fit_rms_mm (RMS) and whose pose misses the rigid markers by at most
  // fitted_face_ray_max_pose_rms_mm, since the depth along the ray is the fitted face's.
  // Without those two limits and at 1.5 mm, the placements on the standard take were 0.05 mm
  // from the truth (median; 1.04 at most, 1174 marker-frames), on stress seeds 1 and 2 0.17 mm,
  // but 30 and 39 of some 1180 beyond 1.5 mm, in frames whose fit missed the seen markers by
  // 1.7 mm (median) against 0.25 (0.52 at the 90th percentile) where the placement was right,
  // or whose pose was off. With them: markers re-acquired within 3 frames of their return 52 ->
  // 56 of 58 on the standard take (labelled samples 10,690 -> 11,950, all within 1.5 mm), 472 ->
  // 515 of 615 on stress seeds 1-5 (labels within 1.5 mm 98.2-98.4% -> 98.4-98.6%), no identity
  // swap. 0: off.
  double fitted_face_ray_radius_mm = 0.8;
  double fitted_face_ray_max_fit_rms_mm = 0.6;
  double fitted_face_ray_max_pose_rms_mm = 0.3;
  // Examine windows around the tracker's predictions when it has them (NOTES.md 7); false:
  // the whole images every frame (the baseline of the benchmark).
  bool window_mode = true;
  // Threads for the per-camera marker extraction (1: everything on the calling thread).
  int threads = 1;
  // Keep every detection and 3-D point in the result (--debug).
  bool keep_details = false;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

// Seconds spent per stage, summed over the frame-sets processed.
struct StageTimes {
  double detect_s = 0;
  double reconstruct_s = 0;
  double track_s = 0;
  double solve_s = 0;
};

struct FrameSetResult {
  int frame = 0;
  double time_s = 0;
  // True when the whole images were examined (first frame, tracker's request, or a window-mode
  // frame that Case 1 did not serve).
  bool full_frame = true;
  std::vector<int> detections_per_camera;
  int points = 0;
  double reprojection_rms_px = 0;  // RMS over the frame's points; 0 without points.
  TrackedFrame tracked;
  ExpressionFrame expression;  // Solved when tracked.labelled and not discarded.
  bool solved = false;
  // keep_details only: every camera's detections (distorted pixels) and the frame's
  // reconstruction (its 3-D points and the views of each).
  std::vector<std::vector<MarkerDetection>> detections;
  FrameReconstruction reconstruction;
};

class FrameSetProcessor {
 public:
  // `model` must outlive the processor. Throws facecap::Error (kBadInput) for bad options, a
  // rig the reconstruction cannot use, or a model the tracker or the solver cannot use.
  FrameSetProcessor(const Rig& rig, const FaceModel& model, const PipelineOptions& options = {});
  ~FrameSetProcessor();

  // images[c]: camera c's frame (8-bit grey), in rig order.
  FrameSetResult Process(int frame, double time_s, std::span<const cv::Mat> images);

  const StageTimes& times() const { return times_; }
  const Tracker& tracker() const { return tracker_; }
  const ExpressionSolver& solver() const { return solver_; }
  const MarkerTemplate& layout() const { return tracker_.layout(); }

 private:
  void DetectAll(std::span<const cv::Mat> images, const TrackerPrediction* prediction);
  void Reconstruct(FrameSetResult* result);
  // After a solve: the missing markers' points at the fitted face (fitted_face_acquisition.h),
  // as recovered markers.
  void AcquireAtTheFittedFace(const ExpressionFrame& expression, TrackedFrame* tracked) const;

  Rig rig_;
  PipelineOptions options_;
  std::vector<TakeMarkerDetector> detectors_;
  Reconstructor reconstructor_;
  Tracker tracker_;
  ExpressionSolver solver_;
  HiddenMarkerPlacement hidden_placement_;
  ParallelFor parallel_;
  StageTimes times_;
  // Per frame, reused.
  std::vector<std::vector<Eigen::Vector2d>> pixels_;
  std::vector<std::vector<char>> weak_;  // [camera][detection]: under min_paired_area_px.
  std::vector<std::vector<MarkerDetection>> detections_;  // keep_details only.
  std::vector<std::vector<SearchWindow>> windows_;
  std::vector<std::vector<char>> used_by_points_;  // [camera][detection]: in a point's views.
  std::vector<SingleViewRay> single_view_rays_;
  FrameReconstruction reconstruction_;
  std::vector<Eigen::Vector3d> points_in_rig_;
  std::optional<ExpressionFrame> previous_expression_;  // The last solved frame's.
};

}  // namespace facecap
