#include "facecap/pipeline/frame_set_processor.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "facecap/face/deformation.h"
#include "facecap/pipeline/fitted_face_acquisition.h"
#include "facecap/track/face_template.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

void PipelineOptions::Check() const {
  detector.Check();
  reconstruction.Check();
  tracker.Check();
  head_pose.Check();
  solver.Check();
  if (!(window_margin_px >= 0) || !std::isfinite(window_margin_px)) {
    throw BadInput("pipeline options: window_margin_px", "must be finite and >= 0");
  }
  if (threads < 1) throw BadInput("pipeline options: threads", "must be at least 1");
  if (min_paired_area_px < 0) {
    throw BadInput("pipeline options: min_paired_area_px", "must be >= 0");
  }
  if (!(fitted_face_radius_mm >= 0) || !std::isfinite(fitted_face_radius_mm)) {
    throw BadInput("pipeline options: fitted_face_radius_mm", "must be finite and >= 0 (0: off)");
  }
  if (!(fitted_face_ray_radius_mm >= 0) || !std::isfinite(fitted_face_ray_radius_mm)) {
    throw BadInput("pipeline options: fitted_face_ray_radius_mm",
                   "must be finite and >= 0 (0: off)");
  }
  if (!(fitted_face_ray_max_fit_rms_mm >= 0) || !(fitted_face_ray_max_pose_rms_mm >= 0)) {
    throw BadInput("pipeline options: fitted_face_ray_max_fit_rms_mm",
                   "and fitted_face_ray_max_pose_rms_mm must be >= 0");
  }
  if (!(fitted_face_max_standard_error >= 0)) {
    throw BadInput("pipeline options: fitted_face_max_standard_error", "must be >= 0");
  }
  if (!(release_residual_mm > 0)) {
    throw BadInput("pipeline options: release_residual_mm", "must be > 0");
  }
  if (!(release_two_view_residual_mm >= 0)) {
    throw BadInput("pipeline options: release_two_view_residual_mm", "must be >= 0 (0: off)");
  }
  if (!(max_fitted_standard_error >= 0)) {
    throw BadInput("pipeline options: max_fitted_standard_error", "must be >= 0");
  }
}

FrameSetProcessor::FrameSetProcessor(const Rig& rig, const FaceModel& model,
                                     const PipelineOptions& options)
    : rig_(rig),
      options_((options.Check(), options)),
      reconstructor_(rig, options.reconstruction),
      tracker_(MarkerTemplateFromFaceModel(model), options.tracker),
      solver_(model, options.solver),
      hidden_placement_(MarkerBasis(model), options.max_fitted_standard_error),
      parallel_(std::min<int>(options.threads, static_cast<int>(rig.cameras.size()))) {
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    detectors_.emplace_back(options.detector, options.calibrate_faint_weak);
  }
  pixels_.resize(rig.cameras.size());
  weak_.resize(rig.cameras.size());
  detections_.resize(rig.cameras.size());
  windows_.resize(rig.cameras.size());
}

FrameSetProcessor::~FrameSetProcessor() = default;

void FrameSetProcessor::DetectAll(std::span<const cv::Mat> images,
                                  const TrackerPrediction* prediction) {
  const auto start = Clock::now();
  const int cameras = static_cast<int>(rig_.cameras.size());
  if (prediction != nullptr) {
    for (int c = 0; c < cameras; ++c) {
      const Camera& camera = rig_.cameras[c];
      windows_[c].clear();
      for (size_t m = 0; m < prediction->positions_in_rig.size(); ++m) {
        const Eigen::Vector3d& position = prediction->positions_in_rig[m];
        const double depth = (camera.cam_from_rig * position).z();
        if (depth <= 0) continue;
        const std::optional<Eigen::Vector2d> pixel = camera.Project(position);
        if (!pixel) continue;
        const double radius_px =
            std::max(camera.fx, camera.fy) * prediction->search_radius_mm[m] / depth +
            options_.window_margin_px;
        windows_[c].push_back({pixel->x(), pixel->y(), radius_px});
      }
    }
  }
  parallel_.Run(cameras, [&](int c) {
    MarkerDetectionResult result;
    if (prediction == nullptr) {
      result = detectors_[c].Detect(images[c]);
    } else if (windows_[c].empty()) {
      result = {};
    } else {
      result = detectors_[c].DetectInWindows(images[c], windows_[c]);
    }
    pixels_[c].clear();
    weak_[c].clear();
    for (const MarkerDetection& detection : result.detections) {
      pixels_[c].emplace_back(detection.x_px, detection.y_px);
      weak_[c].push_back(detection.area_px < options_.min_paired_area_px ? 1 : 0);
    }
    if (options_.keep_details) detections_[c] = std::move(result.detections);
  });
  times_.detect_s += SecondsSince(start);
}

void FrameSetProcessor::Reconstruct(FrameSetResult* result) {
  const auto start = Clock::now();
  reconstructor_.Reconstruct(pixels_, &reconstruction_);
  points_in_rig_.clear();
  double sum_squares = 0;
  for (const ReconstructedPoint& point : reconstruction_.points) {
    points_in_rig_.push_back(point.position_in_rig);
    sum_squares += point.reprojection_rms_px * point.reprojection_rms_px;
  }
  result->points = static_cast<int>(points_in_rig_.size());
  result->reprojection_rms_px =
      points_in_rig_.empty() ? 0.0 : std::sqrt(sum_squares / points_in_rig_.size());
  // The detections no point used, and their rays: for the tracker's single-view lid recovery
  // and the head pose refinement.
  used_by_points_.resize(pixels_.size());
  for (size_t c = 0; c < pixels_.size(); ++c) used_by_points_[c].assign(pixels_[c].size(), 0);
  for (const ViewRef& view : reconstruction_.views) {
    used_by_points_[view.camera][view.detection] = 1;
  }
  single_view_rays_.clear();
  for (size_t c = 0; c < pixels_.size(); ++c) {
    const Camera& camera = rig_.cameras[c];
    for (size_t d = 0; d < pixels_[c].size(); ++d) {
      if (!used_by_points_[c][d]) {
        single_view_rays_.push_back({camera.CenterInRig(), camera.PixelToRayInRig(pixels_[c][d])});
      }
    }
  }
  result->detections_per_camera.clear();
  for (const auto& pixels : pixels_) {
    result->detections_per_camera.push_back(static_cast<int>(pixels.size()));
  }
  if (options_.keep_details) {
    result->detections = detections_;
    result->reconstruction = reconstruction_;
  }
  times_.reconstruct_s += SecondsSince(start);
}

void FrameSetProcessor::AcquireAtTheFittedFace(const ExpressionFrame& expression,
                                               TrackedFrame* tracked) const {
  const std::vector<int> point_of_marker = PointsAtTheFittedFace(
      *tracked, tracker_.neutral_in_face(), expression.fitted_displacement_mm,
      expression.weighed->marker_standard_error_per_mm, points_in_rig_,
      options_.fitted_face_max_standard_error, options_.fitted_face_radius_mm);
  const Rigid3 face_from_rig = tracked->rig_from_face.Inverse();
  // Marker m found at `position_in_rig` (point p of the frame's, or -1 on a single view's ray).
  const auto recover = [&](size_t m, int p, const Eigen::Vector3d& position_in_rig) {
    TrackedMarker& marker = tracked->markers[m];
    marker.state = TrackedMarkerState::kRecovered;
    marker.point = p;
    marker.position_in_rig = position_in_rig;
    marker.displacement_in_face = face_from_rig * position_in_rig - tracker_.neutral_in_face()[m];
    ++tracked->acquired_at_fitted_face;
  };
  std::vector<Eigen::Vector3d>& distractors = tracked->distractors_in_face;
  for (size_t m = 0; m < point_of_marker.size(); ++m) {
    const int p = point_of_marker[m];
    if (p < 0) continue;
    const Eigen::Vector3d in_face = face_from_rig * points_in_rig_[p];
    const Eigen::Vector3d displacement_in_face = in_face - tracker_.neutral_in_face()[m];
    // A point of two views no nearer the fitted face than release_two_view_residual_mm would be
    // released again (Process).
    if (options_.release_two_view_residual_mm > 0 && reconstruction_.points[p].view_count == 2 &&
        (displacement_in_face - expression.fitted_displacement_mm.segment<3>(3 * m)).norm() >
            options_.release_two_view_residual_mm) {
      continue;
    }
    recover(m, p, points_in_rig_[p]);
    // The point is the marker's now, not a spurious point for the next frame to expect.
    std::erase_if(distractors, [&](const Eigen::Vector3d& distractor) {
      return (distractor - in_face).squaredNorm() < 1e-12;
    });
  }
  // On a ray, the marker's depth is the fitted face's: only where the fit explains the seen
  // markers and the rigid markers the pose (the fitted place inherits the pose's error).
  if (!(expression.solve.residual_rms_mm <= options_.fitted_face_ray_max_fit_rms_mm &&
        tracked->pose_rms_mm <= options_.fitted_face_ray_max_pose_rms_mm)) {
    return;
  }
  const std::vector<std::optional<Eigen::Vector3d>> on_ray = RayPointsAtTheFittedFace(
      *tracked, tracker_.neutral_in_face(), expression.fitted_displacement_mm,
      expression.weighed->marker_standard_error_per_mm, single_view_rays_,
      options_.fitted_face_max_standard_error, options_.fitted_face_ray_radius_mm);
  for (size_t m = 0; m < on_ray.size(); ++m) {
    if (on_ray[m]) recover(m, -1, *on_ray[m]);
  }
}

FrameSetResult FrameSetProcessor::Process(int frame, double time_s,
                                          std::span<const cv::Mat> images) {
  if (images.size() != rig_.cameras.size()) {
    throw BadInput("frame " + std::to_string(frame),
                   "expected " + std::to_string(rig_.cameras.size()) + " images, got " +
                       std::to_string(images.size()));
  }
  FrameSetResult result;
  result.frame = frame;
  result.time_s = time_s;

  TrackerPrediction prediction = tracker_.PredictNext();
  if (!options_.window_mode) prediction.wants_full_frame = true;
  result.full_frame = prediction.wants_full_frame;
  DetectAll(images, prediction.wants_full_frame ? nullptr : &prediction);
  Reconstruct(&result);
  auto start = Clock::now();
  result.tracked = tracker_.Evaluate(frame, time_s, points_in_rig_, single_view_rays_);
  times_.track_s += SecondsSince(start);
  // Window mode serves only when the kinematic prediction held (Case 1); otherwise the whole
  // images are examined, since the markers may lie outside the windows.
  if (!prediction.wants_full_frame &&
      (result.tracked.discarded || result.tracked.tracking_case != TrackingCase::kKinematic)) {
    result.full_frame = true;
    DetectAll(images, nullptr);
    Reconstruct(&result);
    start = Clock::now();
    result.tracked = tracker_.Evaluate(frame, time_s, points_in_rig_, single_view_rays_);
    times_.track_s += SecondsSince(start);
  }
  start = Clock::now();
  RefineHeadPoseInImages(rig_, tracker_, reconstruction_, pixels_, used_by_points_,
                         options_.head_pose, &result.tracked);
  times_.track_s += SecondsSince(start);

  // The muscle solve, before the frame is committed: a marker the fitted face misses by more
  // than release_residual_mm while it explains every other marker most likely holds another
  // marker's point (a mouth corner given the nasolabial fold's point follows it for frames). It
  // is reported missing, and the tracker looks for it afresh.
  std::vector<std::optional<Eigen::Vector3d>> fitted_displacements;
  if (result.tracked.labelled && !result.tracked.discarded) {
    start = Clock::now();
    const int markers = static_cast<int>(result.tracked.markers.size());
    std::vector<Eigen::Vector3d> displacements(markers);
    const std::unique_ptr<bool[]> seen(new bool[markers]);
    const std::vector<char> weak_pair =
        WeakPairMarkers(result.tracked.markers, reconstruction_, weak_);
    for (int m = 0; m < markers; ++m) {
      const TrackedMarker& marker = result.tracked.markers[m];
      seen[m] = marker.valid() && !weak_pair[m];
      displacements[m] = marker.displacement_in_face;
    }
    std::array<std::optional<double>, 2> ratios;
    for (int eye = 0; eye < 2; ++eye) {
      if (result.tracked.eyes[eye]) ratios[eye] = result.tracked.eyes[eye]->ratio;
    }
    result.expression =
        solver_.Solve(displacements, std::span<const bool>(seen.get(), markers), ratios,
                      previous_expression_ ? &*previous_expression_ : nullptr);
    result.solved = result.expression.solve.ok();
    if (result.solved) {
      previous_expression_ = result.expression;
      for (const int m :
           MarkersFarFromTheFit(result.expression, displacements, options_.release_residual_mm)) {
        result.tracked.markers[m] = TrackedMarker{};
      }
      if (options_.release_two_view_residual_mm > 0) {
        std::vector<char> two_view(markers, 0);
        for (int m = 0; m < markers; ++m) {
          const int point = result.tracked.markers[m].point;
          two_view[m] = result.tracked.markers[m].valid() && point >= 0 &&
                        reconstruction_.points[point].view_count == 2;
        }
        for (const int m :
             solver_.UncheckedMarkersOffTheFit(result.expression, displacements, two_view,
                                               options_.release_two_view_residual_mm)) {
          result.tracked.markers[m] = TrackedMarker{};
        }
      }
      AcquireAtTheFittedFace(result.expression, &result.tracked);
      // The markers the frame measured, after the releases and the acquisitions above.
      std::vector<std::optional<Eigen::Vector3d>> measured(markers);
      for (int m = 0; m < markers; ++m) {
        if (result.tracked.markers[m].valid()) {
          measured[m] = result.tracked.markers[m].displacement_in_face;
        }
      }
      fitted_displacements = hidden_placement_.Place(
          result.expression.fitted_displacement_mm, result.expression.solve,
          result.expression.weighed->marker_standard_error_per_mm, measured);
    }
    times_.solve_s += SecondsSince(start);
  }
  start = Clock::now();
  tracker_.Commit(result.tracked);
  if (!fitted_displacements.empty()) {
    tracker_.SetFittedDisplacements(frame, std::move(fitted_displacements));
  }
  times_.track_s += SecondsSince(start);
  return result;
}

}  // namespace facecap
