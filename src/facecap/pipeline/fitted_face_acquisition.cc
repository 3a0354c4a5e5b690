#include "facecap/pipeline/fitted_face_acquisition.h"

#include "facecap/util/error.h"

namespace facecap {

namespace {

// Every marker's place on the fitted face, in the rig frame; throws for inputs of different
// marker counts.
std::vector<Eigen::Vector3d> FittedPlacesInRig(const TrackedFrame& tracked,
                                               std::span<const Eigen::Vector3d> neutral_in_face,
                                               const Eigen::VectorXd& fitted_displacement_mm,
                                               std::span<const double> standard_error_per_mm) {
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
  std::vector<Eigen::Vector3d> fitted_in_rig(markers);
  for (int m = 0; m < markers; ++m) {
    fitted_in_rig[m] =
        tracked.rig_from_face *
        Eigen::Vector3d(neutral_in_face[m] + fitted_displacement_mm.segment<3>(3 * m));
  }
  return fitted_in_rig;
}

// Whether `p` lies within radius_mm of a marker other than m: its fitted place, or where it was
// tracked.
bool NearAnother(const TrackedFrame& tracked, std::span<const Eigen::Vector3d> fitted_in_rig, int m,
                 const Eigen::Vector3d& p, double radius_mm) {
  const double radius2 = radius_mm * radius_mm;
  for (int other = 0; other < static_cast<int>(fitted_in_rig.size()); ++other) {
    if (other == m) continue;
    if ((fitted_in_rig[other] - p).squaredNorm() <= radius2) return true;
    const TrackedMarker& marker = tracked.markers[other];
    if (marker.valid() && (marker.position_in_rig - p).squaredNorm() <= radius2) return true;
  }
  return false;
}

// The point of `ray` nearest to `p`, where it lies in front of the ray's origin.
std::optional<Eigen::Vector3d> NearestInFront(const SingleViewRay& ray, const Eigen::Vector3d& p) {
  const double along = (p - ray.origin_in_rig).dot(ray.direction_in_rig);
  if (along <= 0) return std::nullopt;
  return Eigen::Vector3d(ray.origin_in_rig + along * ray.direction_in_rig);
}

}  // namespace

std::vector<int> PointsAtTheFittedFace(const TrackedFrame& tracked,
                                       std::span<const Eigen::Vector3d> neutral_in_face,
                                       const Eigen::VectorXd& fitted_displacement_mm,
                                       std::span<const double> standard_error_per_mm,
                                       std::span<const Eigen::Vector3d> points_in_rig,
                                       double max_standard_error, double radius_mm) {
  const std::vector<Eigen::Vector3d> fitted_in_rig =
      FittedPlacesInRig(tracked, neutral_in_face, fitted_displacement_mm, standard_error_per_mm);
  const int markers = static_cast<int>(tracked.markers.size());
  std::vector<int> taken_point(markers, -1);
  if (!tracked.labelled || tracked.discarded || !(radius_mm > 0)) return taken_point;
  std::vector<char> claimed(points_in_rig.size(), 0);
  for (const TrackedMarker& marker : tracked.markers) {
    if (marker.point >= 0) claimed[marker.point] = 1;
  }
  const double radius2 = radius_mm * radius_mm;
  for (int m = 0; m < markers; ++m) {
    if (tracked.markers[m].valid() || !(standard_error_per_mm[m] <= max_standard_error)) continue;
    int found = -1, count = 0;
    for (size_t p = 0; p < points_in_rig.size(); ++p) {
      if ((points_in_rig[p] - fitted_in_rig[m]).squaredNorm() > radius2) continue;
      ++count;
      found = static_cast<int>(p);
    }
    if (count == 1 && !claimed[found] &&
        !NearAnother(tracked, fitted_in_rig, m, points_in_rig[found], radius_mm)) {
      taken_point[m] = found;
    }
  }
  return taken_point;
}

std::vector<std::optional<Eigen::Vector3d>> RayPointsAtTheFittedFace(
    const TrackedFrame& tracked, std::span<const Eigen::Vector3d> neutral_in_face,
    const Eigen::VectorXd& fitted_displacement_mm, std::span<const double> standard_error_per_mm,
    std::span<const SingleViewRay> rays, double max_standard_error, double radius_mm) {
  const std::vector<Eigen::Vector3d> fitted_in_rig =
      FittedPlacesInRig(tracked, neutral_in_face, fitted_displacement_mm, standard_error_per_mm);
  const int markers = static_cast<int>(tracked.markers.size());
  std::vector<std::optional<Eigen::Vector3d>> placed(markers);
  if (!tracked.labelled || tracked.discarded || !(radius_mm > 0)) return placed;
  const double radius2 = radius_mm * radius_mm;
  std::vector<int> ray_of_marker(markers, -1);
  for (int m = 0; m < markers; ++m) {
    if (tracked.markers[m].valid() || !(standard_error_per_mm[m] <= max_standard_error)) continue;
    int count = 0, found = -1;
    Eigen::Vector3d nearest_on_ray;
    for (size_t r = 0; r < rays.size(); ++r) {
      const std::optional<Eigen::Vector3d> on_ray = NearestInFront(rays[r], fitted_in_rig[m]);
      if (!on_ray || (*on_ray - fitted_in_rig[m]).squaredNorm() > radius2) continue;
      ++count;
      found = static_cast<int>(r);
      nearest_on_ray = *on_ray;
    }
    if (count == 1 && !NearAnother(tracked, fitted_in_rig, m, nearest_on_ray, radius_mm)) {
      placed[m] = nearest_on_ray;
      ray_of_marker[m] = found;
    }
  }
  // One detection shows one marker: a ray that a tracked marker lies on (a lid the tracker placed
  // on it) or that another marker would be placed on too (one behind the other along the
  // camera's line of sight) is not this marker's.
  for (int m = 0; m < markers; ++m) {
    if (ray_of_marker[m] < 0) continue;
    const SingleViewRay& ray = rays[ray_of_marker[m]];
    const auto on_this_ray = [&](const Eigen::Vector3d& p) {
      const std::optional<Eigen::Vector3d> on_ray = NearestInFront(ray, p);
      return on_ray && (*on_ray - p).squaredNorm() < 1e-12;
    };
    for (int other = 0; other < markers && placed[m]; ++other) {
      if (other == m) continue;
      if ((tracked.markers[other].valid() && on_this_ray(tracked.markers[other].position_in_rig)) ||
          ray_of_marker[other] == ray_of_marker[m]) {
        placed[m].reset();
      }
    }
  }
  return placed;
}

}  // namespace facecap
