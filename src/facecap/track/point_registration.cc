#include "facecap/track/point_registration.h"

#include <algorithm>
#include <cmath>

#include "facecap/geometry/horn_alignment.h"
#include "facecap/track/assignment.h"
#include "facecap/util/error.h"

namespace facecap {

void AssignmentIcpOptions::Check() const {
  const std::string where = "assignment ICP options";
  if (!(final_gate_mm > 0)) throw BadInput(where + ": final_gate_mm", "must be > 0");
  if (!(initial_gate_mm >= final_gate_mm)) {
    throw BadInput(where + ": initial_gate_mm", "must be >= final_gate_mm");
  }
  if (!(gate_shrink > 0 && gate_shrink <= 1)) {
    throw BadInput(where + ": gate_shrink", "must be in (0, 1]");
  }
  if (max_iterations < 1) throw BadInput(where + ": max_iterations", "must be >= 1");
}

std::vector<int> AssignToPredictions(std::span<const Eigen::Vector3d> predictions_in_rig,
                                     std::span<const Eigen::Vector3d> points_in_rig, double gate_mm,
                                     const std::vector<char>& active,
                                     const std::vector<char>& taken) {
  return AssignToPredictions(predictions_in_rig, points_in_rig, gate_mm, active, taken, {});
}

std::vector<int> AssignToPredictions(std::span<const Eigen::Vector3d> predictions_in_rig,
                                     std::span<const Eigen::Vector3d> points_in_rig, double gate_mm,
                                     const std::vector<char>& active,
                                     const std::vector<char>& taken,
                                     const ExpectedClutter& clutter) {
  const int markers = static_cast<int>(predictions_in_rig.size());
  const int points = static_cast<int>(points_in_rig.size());
  const std::span<const Eigen::Vector3d> alternatives = clutter.alternatives_in_rig;
  if (!alternatives.empty() && static_cast<int>(alternatives.size()) != markers) {
    throw BadInput("marker assignment: alternatives_in_rig",
                   std::to_string(alternatives.size()) + " alternatives for " +
                       std::to_string(markers) + " markers",
                   "give one per marker, or none");
  }
  // Row r < markers is marker r, row markers + d distractor d.
  const auto squared_distance = [&](int r, int p) {
    if (r >= markers)
      return (clutter.distractors_in_rig[r - markers] - points_in_rig[p]).squaredNorm();
    const double to_prediction = (predictions_in_rig[r] - points_in_rig[p]).squaredNorm();
    if (alternatives.empty()) return to_prediction;
    return std::min(to_prediction, (alternatives[r] - points_in_rig[p]).squaredNorm());
  };
  // Only markers and points with some partner within the gate enter the assignment: the
  // problem splits, and the Hungarian method runs on a few dozen rows at most. Distractors
  // enter where they compete for those points.
  const double gate_squared = gate_mm * gate_mm;
  const double distractor_gate_squared = clutter.distractor_gate_mm * clutter.distractor_gate_mm;
  std::vector<int> rows, columns;
  std::vector<double> gates;
  std::vector<int> column_of_point(points, -1);
  for (int m = 0; m < markers; ++m) {
    if (!active.empty() && !active[m]) continue;
    bool has_partner = false;
    for (int p = 0; p < points; ++p) {
      if (!taken.empty() && taken[p]) continue;
      if (squared_distance(m, p) <= gate_squared) {
        has_partner = true;
        if (column_of_point[p] < 0) {
          column_of_point[p] = static_cast<int>(columns.size());
          columns.push_back(p);
        }
      }
    }
    if (has_partner) {
      rows.push_back(m);
      gates.push_back(gate_squared);
    }
  }
  std::vector<int> point_of_marker(markers, -1);
  if (rows.empty()) return point_of_marker;
  for (int d = 0; d < static_cast<int>(clutter.distractors_in_rig.size()); ++d) {
    for (const int p : columns) {
      if (squared_distance(markers + d, p) <= distractor_gate_squared) {
        rows.push_back(markers + d);
        gates.push_back(distractor_gate_squared);
        break;
      }
    }
  }
  Eigen::MatrixXd cost(rows.size(), columns.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t c = 0; c < columns.size(); ++c) {
      cost(r, c) = squared_distance(rows[r], columns[c]);
    }
  }
  const std::vector<int> column_of_row = SolveGatedAssignment(cost, gates);
  for (size_t r = 0; r < rows.size(); ++r) {
    if (rows[r] < markers && column_of_row[r] >= 0)
      point_of_marker[rows[r]] = columns[column_of_row[r]];
  }
  return point_of_marker;
}

AssignmentIcpResult RegisterByAssignment(std::span<const Eigen::Vector3d> positions_in_face,
                                         std::span<const Eigen::Vector3d> points_in_rig,
                                         const Rigid3& initial_rig_from_face,
                                         const AssignmentIcpOptions& options) {
  options.Check();
  AssignmentIcpResult result;
  result.rig_from_face = initial_rig_from_face;
  const int markers = static_cast<int>(positions_in_face.size());
  std::vector<Eigen::Vector3d> predictions(markers);
  std::vector<Eigen::Vector3d> pair_face, pair_rig;
  double gate_mm = options.initial_gate_mm;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    result.iterations = iteration + 1;
    for (int m = 0; m < markers; ++m) predictions[m] = result.rig_from_face * positions_in_face[m];
    std::vector<int> point_of_marker = AssignToPredictions(predictions, points_in_rig, gate_mm);
    const bool converged =
        gate_mm == options.final_gate_mm && point_of_marker == result.point_of_marker;
    result.point_of_marker = std::move(point_of_marker);
    if (converged) break;
    pair_face.clear();
    pair_rig.clear();
    for (int m = 0; m < markers; ++m) {
      if (result.point_of_marker[m] < 0) continue;
      pair_face.push_back(positions_in_face[m]);
      pair_rig.push_back(points_in_rig[result.point_of_marker[m]]);
    }
    const HornAlignment horn = AlignHorn(pair_face, pair_rig);
    if (!horn.ok()) {
      result.message = "Horn's method on " + std::to_string(pair_face.size()) +
                       " assigned markers failed: " + horn.message;
      return result;
    }
    result.rig_from_face = horn.q_from_p;
    gate_mm = std::max(options.final_gate_mm, gate_mm * options.gate_shrink);
  }
  result.assigned = 0;
  double sum = 0.0;
  for (int m = 0; m < markers; ++m) {
    if (result.point_of_marker[m] < 0) continue;
    ++result.assigned;
    sum += (result.rig_from_face * positions_in_face[m] - points_in_rig[result.point_of_marker[m]])
               .squaredNorm();
  }
  if (result.assigned < 3) {
    result.message = "only " + std::to_string(result.assigned) + " markers assigned";
    return result;
  }
  result.rms_residual_mm = std::sqrt(sum / result.assigned);
  result.ok = true;
  return result;
}

}  // namespace facecap
