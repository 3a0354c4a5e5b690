#include "facecap/recon/reconstruction_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "facecap/detect/detection_accuracy.h"
#include "facecap/detect/take_marker_detector.h"
#include "facecap/io/csv.h"
#include "facecap/io/take_reader.h"
#include "facecap/util/error.h"
#include "facecap/util/progress.h"

namespace facecap {
namespace fs = std::filesystem;
namespace {

constexpr int kSpurious = -1;

// The truth marker each detection images (see the header), or kSpurious.
std::vector<int> LabelDetections(const std::vector<Eigen::Vector2d>& pixels,
                                 const FrameMarkerTruth& truth, int camera, double max_px) {
  std::vector<int> labels(pixels.size(), kSpurious);
  const std::vector<Eigen::Vector2d>& centres = truth.centre_px[camera];
  for (size_t d = 0; d < pixels.size(); ++d) {
    double best = max_px * max_px;
    for (size_t m = 0; m < centres.size(); ++m) {
      if (!(truth.visible_fraction[camera][m] > 0) || !centres[m].allFinite()) continue;
      const double distance2 = (centres[m] - pixels[d]).squaredNorm();
      if (distance2 <= best) {
        best = distance2;
        labels[d] = static_cast<int>(m);
      }
    }
  }
  return labels;
}

}  // namespace

TakeMarkerTruth ReadTakeMarkerTruth(const fs::path& take, int camera_count) {
  TakeMarkerTruth truth;
  const CsvTable markers = ReadCsv(take / "truth" / "markers.csv");
  const int frame_column = markers.Column("frame");
  const int marker_column = markers.Column("marker");
  const int x_column = markers.Column("x_mm");
  const int y_column = markers.Column("y_mm");
  const int z_column = markers.Column("z_mm");
  std::map<std::string, int> index_of_marker;
  for (size_t row = 0; row < markers.rows.size(); ++row) {
    const std::string& name = markers.Text(row, marker_column);
    if (index_of_marker.emplace(name, static_cast<int>(truth.marker_names.size())).second) {
      truth.marker_names.push_back(name);
    }
  }
  const int marker_count = static_cast<int>(truth.marker_names.size());
  const auto frame_of = [&](const CsvTable& table, size_t row, int column) -> FrameMarkerTruth& {
    const int64_t frame = table.Integer(row, column);
    if (frame < 0 || frame > 10'000'000) {
      throw BadInput(table.path.string() + ", line " + std::to_string(row + 2),
                     "frame " + std::to_string(frame) + " is out of range");
    }
    if (frame >= static_cast<int64_t>(truth.frames.size())) {
      FrameMarkerTruth empty;
      empty.markers_in_rig.assign(marker_count, Eigen::Vector3d::Constant(std::nan("")));
      empty.visible.assign(camera_count, std::vector<char>(marker_count, 0));
      empty.visible_fraction.assign(camera_count, std::vector<double>(marker_count, 0.0));
      empty.view_angle_deg.assign(camera_count, std::vector<double>(marker_count, 90.0));
      empty.centre_px.assign(
          camera_count,
          std::vector<Eigen::Vector2d>(marker_count, Eigen::Vector2d::Constant(std::nan(""))));
      truth.frames.resize(frame + 1, empty);
    }
    return truth.frames[frame];
  };
  for (size_t row = 0; row < markers.rows.size(); ++row) {
    FrameMarkerTruth& frame = frame_of(markers, row, frame_column);
    frame.markers_in_rig[index_of_marker.at(markers.Text(row, marker_column))] =
        Eigen::Vector3d(markers.Number(row, x_column), markers.Number(row, y_column),
                        markers.Number(row, z_column));
  }
  for (size_t f = 0; f < truth.frames.size(); ++f) {
    for (int m = 0; m < marker_count; ++m) {
      if (!truth.frames[f].markers_in_rig[m].allFinite()) {
        throw BadInput(markers.path.string(), "frame " + std::to_string(f) +
                                                  " has no row for marker '" +
                                                  truth.marker_names[m] + "'");
      }
    }
  }

  const CsvTable visibility = ReadCsv(take / "truth" / "visibility.csv");
  const int v_frame = visibility.Column("frame");
  const int v_camera = visibility.Column("camera");
  const int v_marker = visibility.Column("marker");
  const int v_visible = visibility.Column("visible");
  const int v_fraction = visibility.Column("visible_fraction");
  const int v_angle = visibility.Column("view_angle_deg");
  const int v_u = visibility.Column("u_px");
  const int v_v = visibility.Column("v_px");
  for (size_t row = 0; row < visibility.rows.size(); ++row) {
    const std::string where = visibility.path.string() + ", line " + std::to_string(row + 2);
    const int64_t camera = visibility.Integer(row, v_camera);
    if (camera < 0 || camera >= camera_count) {
      throw BadInput(where, "camera " + std::to_string(camera) + " is not in the rig (" +
                                std::to_string(camera_count) + " cameras)");
    }
    const auto marker = index_of_marker.find(visibility.Text(row, v_marker));
    if (marker == index_of_marker.end()) {
      throw BadInput(where,
                     "marker '" + visibility.Text(row, v_marker) + "' is not in truth/markers.csv");
    }
    FrameMarkerTruth& frame = frame_of(visibility, row, v_frame);
    frame.visible[camera][marker->second] = visibility.Integer(row, v_visible) != 0;
    frame.visible_fraction[camera][marker->second] = visibility.Number(row, v_fraction);
    frame.view_angle_deg[camera][marker->second] = visibility.Number(row, v_angle);
    frame.centre_px[camera][marker->second] =
        Eigen::Vector2d(visibility.Number(row, v_u), visibility.Number(row, v_v));
  }
  return truth;
}

void ReconstructionEvaluationOptions::Check() const {
  if (!(detection_match_px > 0) || !std::isfinite(detection_match_px)) {
    throw BadInput("evaluation: detection_match_px", "must be a finite distance > 0 px");
  }
  if (!(point_match_mm > 0) || !std::isfinite(point_match_mm)) {
    throw BadInput("evaluation: point_match_mm", "must be a finite distance > 0 mm",
                   "a few millimetres: below the markers' spacing, above the 3-D error");
  }
}

void TakeEvaluationOptions::Check() const {
  detector.Check();
  reconstruction.Check();
  evaluation.Check();
  if (max_frames < 0) throw BadInput("evaluation: max_frames", "must be >= 0 (0: all)");
}

void ReconstructionEvaluation::Add(const ReconstructionEvaluation& other) {
  frames += other.frames;
  detections += other.detections;
  spurious_detections += other.spurious_detections;
  markers_in_two_views += other.markers_in_two_views;
  markers_reconstructed += other.markers_reconstructed;
  for (int band = 0; band < kViewAngleBands; ++band) {
    markers_in_two_views_by_angle[band] += other.markers_in_two_views_by_angle[band];
    markers_reconstructed_by_angle[band] += other.markers_reconstructed_by_angle[band];
  }
  points += other.points;
  matched_points += other.matched_points;
  false_points += other.false_points;
  wrong_correspondences += other.wrong_correspondences;
  squared_error_sum_mm2 += other.squared_error_sum_mm2;
  reference_points += other.reference_points;
  reference_squared_error_sum_mm2 += other.reference_squared_error_sum_mm2;
}

double ReconstructionEvaluation::ReconstructedFraction() const {
  return markers_in_two_views > 0
             ? static_cast<double>(markers_reconstructed) / markers_in_two_views
             : 1.0;
}
double ReconstructionEvaluation::ReconstructedFractionInBand(int band) const {
  return markers_in_two_views_by_angle[band] > 0
             ? static_cast<double>(markers_reconstructed_by_angle[band]) /
                   markers_in_two_views_by_angle[band]
             : 1.0;
}
double ReconstructionEvaluation::WrongCorrespondenceFraction() const {
  return points > 0 ? static_cast<double>(wrong_correspondences) / points : 0.0;
}
double ReconstructionEvaluation::FalsePointsPerFrame() const {
  return frames > 0 ? static_cast<double>(false_points) / frames : 0.0;
}
double ReconstructionEvaluation::RmsErrorMm() const {
  return matched_points > 0 ? std::sqrt(squared_error_sum_mm2 / matched_points) : 0.0;
}
double ReconstructionEvaluation::ReferenceRmsErrorMm() const {
  return reference_points > 0 ? std::sqrt(reference_squared_error_sum_mm2 / reference_points) : 0.0;
}
double ReconstructionEvaluation::RmsRatio() const {
  const double reference = ReferenceRmsErrorMm();
  return reference > 0 ? RmsErrorMm() / reference : std::numeric_limits<double>::infinity();
}

ReconstructionEvaluation EvaluateFrameReconstruction(
    const Rig& rig, std::span<const std::vector<Eigen::Vector2d>> pixels_per_camera,
    const FrameReconstruction& reconstruction, const FrameMarkerTruth& truth,
    const TriangulationOptions& triangulation, const ReconstructionEvaluationOptions& options) {
  const int camera_count = rig.size();
  const int marker_count = static_cast<int>(truth.markers_in_rig.size());
  if (static_cast<int>(pixels_per_camera.size()) != camera_count ||
      static_cast<int>(truth.centre_px.size()) != camera_count) {
    throw BadInput("evaluation", "detections and truth must have one entry per camera of the rig");
  }
  ReconstructionEvaluation result;
  result.frames = 1;

  std::vector<std::vector<int>> labels(camera_count);
  for (int camera = 0; camera < camera_count; ++camera) {
    labels[camera] =
        LabelDetections(pixels_per_camera[camera], truth, camera, options.detection_match_px);
    result.detections += static_cast<int64_t>(labels[camera].size());
    result.spurious_detections +=
        std::count(labels[camera].begin(), labels[camera].end(), kSpurious);
  }

  // Points against markers, one-to-one, closest pairs first.
  struct Pair {
    double distance2;
    int point, marker;
  };
  std::vector<Pair> pairs;
  const double max2 = options.point_match_mm * options.point_match_mm;
  for (size_t p = 0; p < reconstruction.points.size(); ++p) {
    for (int m = 0; m < marker_count; ++m) {
      const double distance2 =
          (reconstruction.points[p].position_in_rig - truth.markers_in_rig[m]).squaredNorm();
      if (distance2 <= max2) pairs.push_back({distance2, static_cast<int>(p), m});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.distance2 != b.distance2 ? a.distance2 < b.distance2 : a.point < b.point;
  });
  std::vector<int> marker_of_point(reconstruction.points.size(), -1);
  std::vector<char> marker_matched(marker_count, 0);
  for (const Pair& pair : pairs) {
    if (marker_of_point[pair.point] >= 0 || marker_matched[pair.marker]) continue;
    marker_of_point[pair.point] = pair.marker;
    marker_matched[pair.marker] = 1;
    ++result.matched_points;
    result.squared_error_sum_mm2 += pair.distance2;
  }
  result.points = static_cast<int64_t>(reconstruction.points.size());
  result.false_points = std::count(marker_of_point.begin(), marker_of_point.end(), -1);
  for (const ReconstructedPoint& point : reconstruction.points) {
    const std::span<const ViewRef> views = reconstruction.ViewsOf(point);
    const int first = labels[views[0].camera][views[0].detection];
    const bool same = std::all_of(views.begin(), views.end(), [&](const ViewRef& view) {
      return labels[view.camera][view.detection] == first;
    });
    // Views all spurious make a false point (counted above), not a wrong pairing of markers.
    if (!same) ++result.wrong_correspondences;
  }

  // Markers seen twice or more, and the reference triangulation from the true correspondences.
  std::vector<TriangulationView> views;
  for (int m = 0; m < marker_count; ++m) {
    int visible_in = 0;
    // The two smallest view angles of the cameras that see it.
    double best_deg = 90, second_deg = 90;
    for (int camera = 0; camera < camera_count; ++camera) {
      if (!truth.visible[camera][m]) continue;
      ++visible_in;
      const double angle_deg = truth.view_angle_deg[camera][m];
      second_deg = std::min(second_deg, std::max(best_deg, angle_deg));
      best_deg = std::min(best_deg, angle_deg);
    }
    if (visible_in >= 2) {
      ++result.markers_in_two_views;
      result.markers_reconstructed += marker_matched[m];
      const int band = ViewAngleBand(kViewAngleBandEdgesDeg, second_deg);
      ++result.markers_in_two_views_by_angle[band];
      result.markers_reconstructed_by_angle[band] += marker_matched[m];
    }
    views.clear();
    for (int camera = 0; camera < camera_count; ++camera) {
      int best = -1;
      double best_distance2 = std::numeric_limits<double>::infinity();
      for (size_t d = 0; d < labels[camera].size(); ++d) {
        if (labels[camera][d] != m) continue;
        const double distance2 =
            (pixels_per_camera[camera][d] - truth.centre_px[camera][m]).squaredNorm();
        if (distance2 < best_distance2) {
          best_distance2 = distance2;
          best = static_cast<int>(d);
        }
      }
      if (best >= 0) {
        views.push_back(
            MakeTriangulationView(rig.cameras[camera], pixels_per_camera[camera][best]));
      }
    }
    if (views.size() < 2) continue;
    const TriangulatedPoint point = Triangulate(views, triangulation);
    if (!point.ok()) continue;
    ++result.reference_points;
    result.reference_squared_error_sum_mm2 +=
        (point.point_in_rig - truth.markers_in_rig[m]).squaredNorm();
  }
  return result;
}

ReconstructionEvaluation EvaluateReconstructionOnTake(const fs::path& take,
                                                      const TakeEvaluationOptions& options) {
  options.Check();
  TakeReader reader(take);
  const Rig& rig = reader.rig();
  const TakeMarkerTruth truth = ReadTakeMarkerTruth(take, rig.size());
  int frames = reader.frame_count();
  if (options.max_frames > 0) frames = std::min(frames, options.max_frames);
  if (static_cast<int>(truth.frames.size()) < frames) {
    throw BadInput((take / "truth").string(),
                   "has " + std::to_string(truth.frames.size()) + " frames of truth, the take " +
                       std::to_string(frames),
                   "evaluate a simulated take as `facecap simulate` wrote it");
  }
  std::vector<TakeMarkerDetector> detectors;
  for (int camera = 0; camera < rig.size(); ++camera) {
    detectors.emplace_back(options.detector, options.calibrate_faint_weak);
  }
  Reconstructor reconstructor(rig, options.reconstruction);
  FrameReconstruction reconstruction;
  std::vector<std::vector<Eigen::Vector2d>> pixels(rig.size());
  ReconstructionEvaluation total;
  std::optional<ProgressBar> progress;
  if (options.show_progress) progress.emplace("evaluate", frames, "frames");
  for (int frame = 0; frame < frames; ++frame) {
    const std::vector<cv::Mat> images = reader.ReadFrameSet(frame);
    for (int camera = 0; camera < rig.size(); ++camera) {
      pixels[camera].clear();
      for (const MarkerDetection& detection : detectors[camera].Detect(images[camera]).detections) {
        pixels[camera].emplace_back(detection.x_px, detection.y_px);
      }
    }
    reconstructor.Reconstruct(pixels, &reconstruction);
    total.Add(EvaluateFrameReconstruction(rig, pixels, reconstruction, truth.frames[frame],
                                          options.reconstruction.triangulation,
                                          options.evaluation));
    if (progress) progress->Update(frame + 1);
  }
  if (progress) progress->Finish();
  return total;
}

}  // namespace facecap
