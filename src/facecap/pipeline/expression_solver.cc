#include "facecap/pipeline/expression_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "facecap/face/deformation.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

constexpr int kClosureSamples = 41;

bool IsLidMarker(const Marker& marker) {
  return (marker.group == "eye_left" || marker.group == "eye_right") &&
         (marker.role == "upper_lid" || marker.role == "lower_lid");
}

}  // namespace

ExpressionSolver::ExpressionSolver(const FaceModel& model, const MuscleSolverOptions& options)
    : contraction_names_(ContractionNames(model.muscles)),
      solver_(
          [&] {
            Eigen::MatrixXd basis = MarkerBasis(model);
            // Lid rows are zeroed for the rank check only; Solve drops them as unseen.
            for (size_t m = 0; m < model.layout.markers.size(); ++m) {
              if (IsLidMarker(model.layout.markers[m])) basis.middleRows(3 * m, 3).setZero();
            }
            return basis;
          }(),
          options),
      mouth_open_(MouthOpenIndex(model.muscles)),
      eyelid_({EyelidLeftIndex(model.muscles), EyelidRightIndex(model.muscles)}) {
  for (const Marker& marker : model.layout.markers) lid_marker_.push_back(IsLidMarker(marker));

  // The ratio curve of each eye under its eyelid alone, as the simulator deforms (sequential).
  const FaceDeformer deformer(model);
  const std::array<std::string, 2> sides = {"eye_left", "eye_right"};
  for (int eye = 0; eye < 2; ++eye) {
    int upper = -1, lower = -1;
    for (size_t m = 0; m < model.layout.markers.size(); ++m) {
      const Marker& marker = model.layout.markers[m];
      if (marker.group != sides[eye]) continue;
      if (marker.role == "upper_lid") upper = static_cast<int>(m);
      if (marker.role == "lower_lid") lower = static_cast<int>(m);
    }
    if (upper < 0 || lower < 0) continue;
    const auto lid_distance = [&](double closure) {
      Eigen::VectorXd contractions = Eigen::VectorXd::Zero(ContractionCount(model.muscles));
      contractions[eyelid_[eye]] = closure;
      const DeformedFace face = deformer.Deform(contractions, DeformMode::kSequential);
      return (face.marker_positions[upper] - face.marker_positions[lower]).norm();
    };
    const double neutral = lid_distance(0.0);
    for (int i = 0; i < kClosureSamples; ++i) {
      ratio_by_closure_[eye].push_back(lid_distance(i / (kClosureSamples - 1.0)) / neutral);
    }
  }
}

double ExpressionSolver::EyelidClosure(int eye, double ratio) const {
  const std::vector<double>& curve = ratio_by_closure_.at(eye);
  if (curve.empty() || !std::isfinite(ratio)) return std::numeric_limits<double>::quiet_NaN();
  // The curve falls from 1 at closure 0; read it where it first crosses `ratio`.
  if (ratio >= curve.front()) return 0.0;
  for (size_t i = 1; i < curve.size(); ++i) {
    if (curve[i] <= ratio) {
      const double t = (curve[i - 1] - ratio) / (curve[i - 1] - curve[i]);
      return (i - 1 + t) / (curve.size() - 1.0);
    }
  }
  return 1.0;
}

ExpressionFrame ExpressionSolver::Solve(std::span<const Eigen::Vector3d> displacement_in_face,
                                        std::span<const bool> marker_seen,
                                        const std::array<std::optional<double>, 2>& eye_ratios,
                                        std::span<const double> previous) const {
  const int markers = marker_count();
  if (static_cast<int>(displacement_in_face.size()) != markers ||
      static_cast<int>(marker_seen.size()) != markers) {
    throw BadInput("muscle solve", "expected " + std::to_string(markers) + " markers, got " +
                                       std::to_string(displacement_in_face.size()));
  }
  Eigen::VectorXd g(3 * markers);
  const std::unique_ptr<bool[]> seen(new bool[markers]);
  for (int m = 0; m < markers; ++m) {
    g.segment<3>(3 * m) = displacement_in_face[m];
    seen[m] = marker_seen[m] && !lid_marker_[m];
  }
  ExpressionFrame frame;
  frame.solve = solver_.Solve(g, std::span<const bool>(seen.get(), markers), previous);
  frame.contractions = Eigen::VectorXd::Constant(static_cast<int>(contraction_names_.size()),
                                                 std::numeric_limits<double>::quiet_NaN());
  if (frame.solve.ok()) {
    // A muscle the markers in view do not determine was only held at its previous value: it is
    // reported unknown (NaN), not as a measurement.
    for (int j = 0; j < frame.solve.contractions.size(); ++j) {
      if (frame.solve.determined[j]) frame.contractions[j] = frame.solve.contractions[j];
    }
  }
  for (int eye = 0; eye < 2; ++eye) {
    if (eye_ratios[eye]) frame.contractions[eyelid_[eye]] = EyelidClosure(eye, *eye_ratios[eye]);
  }
  return frame;
}

}  // namespace facecap
