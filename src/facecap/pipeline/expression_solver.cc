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

// The contractions of the last frame's solve, the active set's warm start (empty: none).
std::span<const double> PreviousContractions(const ExpressionFrame* previous) {
  if (previous == nullptr || !previous->solve.ok()) return {};
  return {previous->solve.contractions.data(),
          static_cast<size_t>(previous->solve.contractions.size())};
}

}  // namespace

void ExpressionSolverOptions::Check() const {
  bounds.Check();
  const std::string where = "ExpressionSolverOptions";
  if (max_sequential_steps < 1) {
    throw BadInput(where + ": field 'max_sequential_steps'", "must be >= 1");
  }
  if (!(outlier_residual_mm > 0.0)) {
    throw BadInput(where + ": field 'outlier_residual_mm'", "must be > 0 (infinity: never)");
  }
  if (max_outlier_markers < 0) {
    throw BadInput(where + ": field 'max_outlier_markers'", "must be >= 0");
  }
  if (!(step_tolerance > 0.0) || !std::isfinite(step_tolerance)) {
    throw BadInput(where + ": field 'step_tolerance'", "must be a finite number > 0");
  }
}

ExpressionSolver::ExpressionSolver(const FaceModel& model, const ExpressionSolverOptions& options)
    : contraction_names_(ContractionNames(model.muscles)),
      options_((options.Check(), options)),
      solver_(
          [&] {
            Eigen::MatrixXd basis = MarkerBasis(model);
            // Lid rows are zeroed for the rank check only; Solve drops them as unseen.
            for (size_t m = 0; m < model.layout.markers.size(); ++m) {
              if (IsLidMarker(model.layout.markers[m])) basis.middleRows(3 * m, 3).setZero();
            }
            return basis;
          }(),
          options.bounds),
      deformer_(model),
      neutral_markers_(deformer_.DeformMarkers(
          Eigen::VectorXd::Zero(ContractionCount(model.muscles)), DeformMode::kSequential)),
      mouth_open_(MouthOpenIndex(model.muscles)),
      eyelid_({EyelidLeftIndex(model.muscles), EyelidRightIndex(model.muscles)}) {
  for (const Marker& marker : model.layout.markers) lid_marker_.push_back(IsLidMarker(marker));

  // The ratio curve of each eye under its eyelid alone, as the simulator deforms (sequential).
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
      const std::vector<Eigen::Vector3d> markers =
          deformer_.DeformMarkers(contractions, DeformMode::kSequential);
      return (markers[upper] - markers[lower]).norm();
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

std::vector<int> MarkersFarFromTheFit(const ExpressionFrame& frame,
                                      std::span<const Eigen::Vector3d> displacement_in_face,
                                      double residual_mm) {
  std::vector<int> far;
  for (const int m : frame.outlier_markers) {
    if ((frame.fitted_displacement_mm.segment<3>(3 * m) - displacement_in_face[m]).norm() >
        residual_mm) {
      far.push_back(m);
    }
  }
  return far;
}

std::vector<int> ExpressionSolver::UncheckedMarkersOffTheFit(
    const ExpressionFrame& frame, std::span<const Eigen::Vector3d> displacement_in_face,
    std::span<const char> unchecked, double residual_mm) const {
  const int markers = marker_count();
  if (static_cast<int>(displacement_in_face.size()) != markers ||
      static_cast<int>(unchecked.size()) != markers) {
    throw BadInput("muscle solve: unchecked markers",
                   "expected " + std::to_string(markers) + " markers, got " +
                       std::to_string(displacement_in_face.size()) + " displacements and " +
                       std::to_string(unchecked.size()) + " flags");
  }
  std::vector<int> off;
  if (!frame.solve.ok() || frame.weighed == nullptr) return off;
  const auto residual = [&](int m) {
    return (frame.fitted_displacement_mm.segment<3>(3 * m) - displacement_in_face[m]).norm();
  };
  for (int m = 0; m < markers; ++m) {
    if (frame.weighed->marker_seen[m] && residual(m) > options_.outlier_residual_mm) return off;
  }
  for (int m = 0; m < markers; ++m) {
    if (unchecked[m] && !lid_marker_[m] && residual(m) > residual_mm) off.push_back(m);
  }
  return off;
}

ExpressionFrame ExpressionSolver::Solve(std::span<const Eigen::Vector3d> displacement_in_face,
                                        std::span<const bool> marker_seen,
                                        const std::array<std::optional<double>, 2>& eye_ratios,
                                        const ExpressionFrame* previous) const {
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
  const std::span<const bool> fitted(seen.get(), markers);
  Eigen::VectorXd eyelids = Eigen::VectorXd::Constant(static_cast<int>(contraction_names_.size()),
                                                      std::numeric_limits<double>::quiet_NaN());
  for (int eye = 0; eye < 2; ++eye) {
    if (eye_ratios[eye]) eyelids[eyelid_[eye]] = EyelidClosure(eye, *eye_ratios[eye]);
  }
  // A marker the fitted face misses by more than outlier_residual_mm is a measurement the model
  // cannot explain (a mislabelled or misplaced point). The worst such is left out and the face
  // fitted again, up to max_outlier_markers times; the markers are left out only when that ends
  // with a fit that explains every marker still in, else the fit of them all stands (leaving
  // out markers until the rest agree with a wrong face is worse than the wrong face).
  Eigen::VectorXd model(3 * markers);
  const auto fit = [&](ExpressionFrame* result) {
    // Most frames see the markers the last one saw: its weighing serves again.
    const bool same_markers =
        previous != nullptr && previous->weighed != nullptr &&
        std::equal(fitted.begin(), fitted.end(), previous->weighed->marker_seen.begin(),
                   previous->weighed->marker_seen.end());
    result->weighed = same_markers
                          ? previous->weighed
                          : std::make_shared<const MuscleSolverMarkers>(solver_.Weigh(fitted));
    if (options_.deformation == DeformMode::kSequential) {
      FitSequential(g, fitted, eyelids, previous, result, &model);
      if (!result->solve.ok()) return -1;
    } else {
      result->solve = solver_.Solve(g, *result->weighed, PreviousContractions(previous));
      if (!result->solve.ok()) return -1;
      model = solver_.solver().design() * result->solve.contractions;
    }
    result->fitted_displacement_mm = model;
    int worst = -1;
    double worst_residual = options_.outlier_residual_mm;
    for (int m = 0; m < markers; ++m) {
      const double residual = (model.segment<3>(3 * m) - g.segment<3>(3 * m)).norm();
      if (seen[m] && residual > worst_residual) {
        worst = m;
        worst_residual = residual;
      }
    }
    return worst;
  };
  int worst = fit(&frame);
  if (worst >= 0 && options_.max_outlier_markers > 0) {
    const std::vector<bool> all_seen(seen.get(), seen.get() + markers);
    ExpressionFrame reduced;
    while (worst >= 0 &&
           static_cast<int>(reduced.outlier_markers.size()) < options_.max_outlier_markers) {
      seen[worst] = false;
      reduced.outlier_markers.push_back(worst);
      worst = fit(&reduced);
    }
    if (worst < 0 && reduced.solve.ok()) {
      frame = std::move(reduced);
    } else {
      for (int m = 0; m < markers; ++m) seen[m] = all_seen[m];
    }
  }
  frame.contractions = eyelids;
  if (frame.solve.ok()) {
    // A muscle the markers in view do not determine was only held at its previous value: it is
    // reported unknown (NaN), not as a measurement.
    for (int j = 0; j < frame.solve.contractions.size(); ++j) {
      if (frame.solve.determined[j]) frame.contractions[j] = frame.solve.contractions[j];
    }
  }
  return frame;
}

void ExpressionSolver::FitSequential(const Eigen::VectorXd& g, std::span<const bool> fitted,
                                     const Eigen::VectorXd& eyelids,
                                     const ExpressionFrame* previous, ExpressionFrame* frame,
                                     Eigen::VectorXd* model) const {
  const int markers = marker_count();
  const Eigen::MatrixXd& basis = solver_.solver().design();
  // The full contraction vector the deformer takes: the solve's, the eyelids as read (they move
  // the skin next to the lids last, after the muscles), 0 where unknown.
  Eigen::VectorXd full = Eigen::VectorXd::Zero(static_cast<int>(contraction_names_.size()));
  for (int eye = 0; eye < 2; ++eye) {
    if (std::isfinite(eyelids[eyelid_[eye]])) full[eyelid_[eye]] = eyelids[eyelid_[eye]];
  }
  const int n = solver_.contractions();
  const MuscleSolverMarkers& weighed = *frame->weighed;
  const std::span<const double> warm_start = PreviousContractions(previous);
  // Sequential displacements at `c`, and their squared misfit to g over the fitted markers.
  Eigen::VectorXd displacement(3 * markers);
  const auto misfit2_of = [&](const Eigen::VectorXd& displacements) {
    double misfit2 = 0;
    for (int m = 0; m < markers; ++m) {
      if (fitted[m])
        misfit2 += (displacements.segment<3>(3 * m) - g.segment<3>(3 * m)).squaredNorm();
    }
    return misfit2;
  };
  const auto evaluate = [&](const Eigen::VectorXd& c) {
    full.head(n) = c;
    const std::vector<Eigen::Vector3d> moved =
        deformer_.DeformMarkers(full, DeformMode::kSequential);
    for (int m = 0; m < markers; ++m) {
      displacement.segment<3>(3 * m) = moved[m] - neutral_markers_[m];
    }
    return misfit2_of(displacement);
  };
  // The first step's departure: the last frame's, which the face has barely moved from (the
  // iteration then starts next to its fixed point and needs about half the steps), else none
  // (Eq. 3's linear solve).
  const bool warm = previous != nullptr && previous->departure_mm.size() == 3 * markers;
  frame->solve =
      solver_.Solve(warm ? Eigen::VectorXd(g - previous->departure_mm) : g, weighed, warm_start);
  if (!frame->solve.ok()) return;
  double misfit2 = evaluate(frame->solve.contractions);
  *model = displacement;
  frame->sequential_steps = 0;
  // The departure the last solve was made with, and the step before's departure in and out.
  Eigen::VectorXd input = warm ? previous->departure_mm : Eigen::VectorXd::Zero(3 * markers);
  Eigen::VectorXd last_input, last_output;
  for (int step = 0; step < options_.max_sequential_steps; ++step) {
    const Eigen::VectorXd output = *model - basis * frame->solve.contractions;
    // The chord step takes `output` as the next departure. Where the model bends hard it
    // converges slowly (7 frames of the standard take reached the 20-step limit); Anderson
    // mixing of depth 1 (Walker and Ni 2011) takes the combination of the last two outputs
    // whose changes (output - input) cancel best, and is dropped for the plain step when it
    // fits worse.
    Eigen::VectorXd mixed;
    if (last_output.size() > 0) {
      const Eigen::VectorXd change_of_change = (output - input) - (last_output - last_input);
      const double norm2 = change_of_change.squaredNorm();
      if (norm2 > 0.0) {
        mixed = output - change_of_change.dot(output - input) / norm2 * (output - last_output);
      }
    }
    last_input = input;
    last_output = output;
    const auto try_step = [&](const Eigen::VectorXd& departure) -> std::optional<double> {
      MuscleSolve next = solver_.Solve(g - departure, weighed, warm_start);
      if (!next.ok()) return std::nullopt;
      const Eigen::VectorXd step_change = next.contractions - frame->solve.contractions;
      const double change = step_change.cwiseAbs().maxCoeff();
      if (change <= options_.step_tolerance) {
        // The last step: its face is the last one moved along M by the change (the chord
        // model), which the sequential model departs from by the square of a change this small
        // (a deformation saved a frame).
        *model += basis * step_change;
        misfit2 = misfit2_of(*model);
      } else {
        const double next_misfit2 = evaluate(next.contractions);
        // A step can overshoot where the model bends hard; one that fits worse is not taken.
        if (next_misfit2 > misfit2) return std::nullopt;
        misfit2 = next_misfit2;
        *model = displacement;
      }
      frame->solve = std::move(next);
      input = departure;
      return change;
    };
    std::optional<double> change = mixed.size() > 0 ? try_step(mixed) : std::nullopt;
    if (!change && mixed.size() > 0) last_output.resize(0);  // Start the mixing again.
    if (!change) change = try_step(output);
    if (!change) break;
    frame->sequential_steps = step + 1;
    if (*change <= options_.step_tolerance) break;
  }
  frame->solve.residual_rms_mm =
      frame->solve.markers_seen > 0 ? std::sqrt(misfit2 / frame->solve.markers_seen) : 0.0;
  frame->departure_mm = *model - basis * frame->solve.contractions;
}

}  // namespace facecap
