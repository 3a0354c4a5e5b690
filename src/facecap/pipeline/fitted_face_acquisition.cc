#include "facecap/pipeline/fitted_face_acquisition.h"

#include "facecap/util/error.h"

namespace facecap {

std::vector<int> PointsAtTheFittedFace(const TrackedFrame& tracked,
                                       std::span<const Eigen::Vector3d> neutral_in_face,
                                       const Eigen::VectorXd& fitted_displacement_mm,
                                       std::span<const double> standard_error_per_mm,
                                       std::span<const Eigen::Vector3d> points_in_rig,
                                       double max_standard_error, double radius_mm) {
  const int markers = static_cast<int>(tracked.markers.size());
  if (static_cast<int>(neutral_in_face.size()) != markers ||
      fitted_displacement_mm.size() != 3 * markers ||
      static_cast<int>(standard_error_per_mm.size()) != markers) {
    throw BadInput("fitted-face acquisition",
                   std::to_string(markers) + " tracked markers, " +
                       std::to_string(neutral_in_face.size()) + " neutral positions, " +
                       std::to_string(fitted_displacement_mm.size()) + " fitted coordinates and " +
                       std::to_string(standard_error_per_mm.size()) + " standard errors");
  }
  std::vector<int> taken_point(markers, -1);
  if (!tracked.labelled || tracked.discarded || !(radius_mm > 0)) return taken_point;
  std::vector<Eigen::Vector3d> fitted_in_rig(markers);
  for (int m = 0; m < markers; ++m) {
    fitted_in_rig[m] =
        tracked.rig_from_face *
        Eigen::Vector3d(neutral_in_face[m] + fitted_displacement_mm.segment<3>(3 * m));
  }
  std::vector<char> claimed(points_in_rig.size(), 0);
  for (const TrackedMarker& marker : tracked.markers) {
    if (marker.point >= 0) claimed[marker.point] = 1;
  }
  const double radius2 = radius_mm * radius_mm;
  // Whether point p is within radius_mm of a marker other than m: its fitted place, or where it
  // was tracked.
  const auto near_another = [&](int m, const Eigen::Vector3d& p) {
    for (int other = 0; other < markers; ++other) {
      if (other == m) continue;
      if ((fitted_in_rig[other] - p).squaredNorm() <= radius2) return true;
      const TrackedMarker& marker = tracked.markers[other];
      if (marker.valid() && (marker.position_in_rig - p).squaredNorm() <= radius2) return true;
    }
    return false;
  };
  for (int m = 0; m < markers; ++m) {
    if (tracked.markers[m].valid() || !(standard_error_per_mm[m] <= max_standard_error)) continue;
    int found = -1, count = 0;
    for (size_t p = 0; p < points_in_rig.size(); ++p) {
      if ((points_in_rig[p] - fitted_in_rig[m]).squaredNorm() > radius2) continue;
      ++count;
      found = static_cast<int>(p);
    }
    if (count == 1 && !claimed[found] && !near_another(m, points_in_rig[found])) {
      taken_point[m] = found;
    }
  }
  return taken_point;
}

}  // namespace facecap
