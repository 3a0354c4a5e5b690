#include "facecap/pipeline/hidden_marker_placement.h"

#include <string>
#include <utility>

#include "facecap/util/error.h"

namespace facecap {

HiddenMarkerPlacement::HiddenMarkerPlacement(Eigen::MatrixXd basis, double max_standard_error)
    : basis_(std::move(basis)),
      max_standard_error_(max_standard_error),
      last_measured_(basis_.rows() / 3) {}

std::vector<std::optional<Eigen::Vector3d>> HiddenMarkerPlacement::Place(
    const Eigen::VectorXd& fitted_displacement_mm, const MuscleSolve& solve,
    std::span<const double> standard_error_per_mm,
    std::span<const std::optional<Eigen::Vector3d>> measured_displacement_mm) {
  const size_t markers = last_measured_.size();
  const Eigen::Index contractions = basis_.cols();
  if (static_cast<size_t>(fitted_displacement_mm.size()) != 3 * markers ||
      standard_error_per_mm.size() != markers || measured_displacement_mm.size() != markers ||
      solve.contractions.size() != contractions ||
      static_cast<Eigen::Index>(solve.determined.size()) != contractions) {
    throw BadInput("hidden marker placement",
                   "expected " + std::to_string(markers) + " markers and " +
                       std::to_string(contractions) + " contractions, got " +
                       std::to_string(fitted_displacement_mm.size()) + " fitted coordinates, " +
                       std::to_string(standard_error_per_mm.size()) + " standard errors, " +
                       std::to_string(measured_displacement_mm.size()) + " measurements, " +
                       std::to_string(solve.contractions.size()) + " contractions");
  }
  std::vector<std::optional<Eigen::Vector3d>> placed(markers);
  for (size_t m = 0; m < markers; ++m) {
    std::optional<Measured>& last = last_measured_[m];
    if (standard_error_per_mm[m] <= max_standard_error_) {
      placed[m] = fitted_displacement_mm.segment<3>(3 * m);
    } else if (!measured_displacement_mm[m] && last) {
      Eigen::Vector3d moved = last->displacement_mm;
      for (Eigen::Index j = 0; j < contractions; ++j) {
        if (!solve.determined[j] || !last->determined[j]) continue;
        moved += basis_.block<3, 1>(3 * m, j) * (solve.contractions[j] - last->contractions[j]);
      }
      placed[m] = moved;
    }
    if (measured_displacement_mm[m]) {
      // Assigned into the storage of the frame before: no allocation after the first.
      if (!last) last.emplace();
      last->displacement_mm = *measured_displacement_mm[m];
      last->contractions = solve.contractions;
      last->determined = solve.determined;
    }
  }
  return placed;
}

}  // namespace facecap
