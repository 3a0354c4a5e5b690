#include "facecap/track/lost_marker_groups.h"

#include <algorithm>
#include <limits>

#include "facecap/track/point_registration.h"
#include "facecap/util/error.h"

namespace facecap {

void LostMarkerGroupOptions::Check() const {
  const std::string where = "lost marker groups: ";
  if (!(search_radius_mm > 0)) throw BadInput(where + "search_radius_mm", "must be > 0");
  if (!(group_radius_mm >= 0)) throw BadInput(where + "group_radius_mm", "must be >= 0");
  if (!(gate_mm > 0)) throw BadInput(where + "gate_mm", "must be > 0");
  if (min_assigned < 2) {
    throw BadInput(where + "min_assigned", "must be >= 2",
                   "one marker alone cannot tell its own point from a neighbour's");
  }
}

LostMarkerGroups AssignLostMarkersByGroup(std::span<const Eigen::Vector3d> predicted,
                                          std::span<const Eigen::Vector3d> free_points,
                                          std::span<const int> current,
                                          const LostMarkerGroupOptions& options) {
  options.Check();
  const int markers = static_cast<int>(predicted.size());
  const int points = static_cast<int>(free_points.size());
  if (static_cast<int>(current.size()) != markers) {
    throw BadInput(
        "lost marker groups: current",
        std::to_string(current.size()) + " entries for " + std::to_string(markers) + " markers",
        "give one per marker (-1: none)");
  }
  LostMarkerGroups result;
  result.decided.assign(markers, 0);
  result.point_of_marker.assign(current.begin(), current.end());
  std::vector<char> grouped(markers, 0), used(points, 0);
  std::vector<Eigen::Vector3d> shifted(markers);
  while (true) {
    int best_count = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    std::vector<char> best_group;
    std::vector<int> best_points;
    std::vector<std::vector<int>> rivals;  // Assignments as good as the best.
    for (int anchor = 0; anchor < markers; ++anchor) {
      if (grouped[anchor]) continue;
      std::vector<char> group(markers, 0);
      for (int m = 0; m < markers; ++m) {
        group[m] =
            !grouped[m] && (predicted[m] - predicted[anchor]).norm() <= options.group_radius_mm;
      }
      for (int p = 0; p < points; ++p) {
        if (used[p]) continue;
        const Eigen::Vector3d offset = free_points[p] - predicted[anchor];
        if (offset.norm() > options.search_radius_mm) continue;
        for (int m = 0; m < markers; ++m) shifted[m] = predicted[m] + offset;
        const std::vector<int> assigned =
            AssignToPredictions(shifted, free_points, options.gate_mm, group, used);
        int count = 0;
        double cost = 0;
        for (int m = 0; m < markers; ++m) {
          if (assigned[m] < 0) continue;
          ++count;
          cost += (shifted[m] - free_points[assigned[m]]).squaredNorm();
        }
        if (count < best_count) continue;
        if (count > best_count) rivals.clear();
        rivals.push_back(assigned);
        if (count == best_count && !(cost < best_cost)) continue;
        best_count = count;
        best_cost = cost;
        best_group = group;
        best_points = assigned;
      }
    }
    if (best_count < options.min_assigned) break;
    // Whether `other` gives a marker k that `counts(k)` a point the best gives another marker of
    // the group.
    const auto gives_a_best_point = [&](std::span<const int> other, auto counts) {
      for (int m = 0; m < markers; ++m) {
        if (!best_group[m] || best_points[m] < 0) continue;
        for (int k = 0; k < markers; ++k) {
          if (k != m && counts(k) && other[k] == best_points[m]) return true;
        }
      }
      return false;
    };
    const auto in_group = [&](int k) { return best_group[k] != 0; };
    // A swap within the group.
    const auto swaps = [&](std::span<const int> other) {
      return gives_a_best_point(other, in_group);
    };
    const bool ambiguous = std::any_of(rivals.begin(), rivals.end(), [&](const auto& rival) {
      return rival != best_points && swaps(rival);
    });
    // A point another lost marker holds, outside the group and not moved by a decision yet.
    const bool held_outside =
        gives_a_best_point(current, [&](int k) { return !best_group[k] && !result.decided[k]; });
    // No marker of the group holds a point: their predictions have drifted beyond the gates, and
    // stay there for as long as the markers are not found (the fitted face does not see them).
    bool none_held = true;
    for (int m = 0; m < markers; ++m) none_held = none_held && !(best_group[m] && current[m] >= 0);
    const bool decides = !ambiguous && (swaps(current) || none_held) && !held_outside;
    for (int m = 0; m < markers; ++m) {
      if (!best_group[m]) continue;
      grouped[m] = 1;
      result.decided[m] = decides;
      if (decides) result.point_of_marker[m] = best_points[m];
      if (result.point_of_marker[m] >= 0) used[result.point_of_marker[m]] = 1;
    }
  }
  return result;
}

std::vector<int> AssignLonePoints(std::span<const Eigen::Vector3d> missing_predicted,
                                  std::span<const char> may_take,
                                  std::span<const Eigen::Vector3d> points, std::vector<char> taken,
                                  std::span<const Eigen::Vector3d> free_before, double radius_mm,
                                  double new_point_mm) {
  const int missing = static_cast<int>(missing_predicted.size());
  const int count = static_cast<int>(points.size());
  if (static_cast<int>(may_take.size()) != missing || static_cast<int>(taken.size()) != count) {
    throw BadInput("lone points", "expected a flag per missing marker and per point");
  }
  std::vector<int> point_of_marker(missing, -1);
  const auto near = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double distance) {
    return (a - b).squaredNorm() < distance * distance;
  };
  for (int m = 0; m < missing; ++m) {
    if (!may_take[m]) continue;
    int lone = -1, candidates = 0;
    for (int p = 0; p < count; ++p) {
      if (taken[p] || !near(points[p], missing_predicted[m], radius_mm)) continue;
      ++candidates;
      lone = p;
    }
    if (candidates != 1) continue;
    const bool there_before = std::any_of(
        free_before.begin(), free_before.end(),
        [&](const Eigen::Vector3d& before) { return near(before, points[lone], new_point_mm); });
    bool shared = false;
    for (int o = 0; o < missing && !shared; ++o) {
      shared =
          o != m && point_of_marker[o] < 0 && near(points[lone], missing_predicted[o], radius_mm);
    }
    if (there_before || shared) continue;
    point_of_marker[m] = lone;
    taken[lone] = 1;
  }
  return point_of_marker;
}

}  // namespace facecap
