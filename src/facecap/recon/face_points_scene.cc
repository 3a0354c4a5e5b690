#include "facecap/recon/face_points_scene.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "facecap/camera/standard_rigs.h"
#include "facecap/util/error.h"

namespace facecap {

FacePointsScene MakeFacePointsScene(const Rig& rig, const FacePointsSceneOptions& options) {
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> noise(0, options.noise_px);

  const Eigen::Vector3d center_in_rig = StandardRigTargetInRig(rig);
  Eigen::Vector3d mean_camera_center = Eigen::Vector3d::Zero();
  for (const Camera& camera : rig.cameras) mean_camera_center += camera.CenterInRig();
  mean_camera_center /= rig.size();
  // Face axes: z out of the face toward the cameras, y up (rig -y), x completing.
  const Eigen::Vector3d z_face = (mean_camera_center - center_in_rig).normalized();
  const Eigen::Vector3d y_face =
      (-Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitY().dot(z_face) * z_face).normalized();
  Eigen::Matrix3d rig_from_face_rotation;
  rig_from_face_rotation << y_face.cross(z_face), y_face, z_face;

  FacePointsScene scene;
  scene.pixels.resize(rig.size());
  scene.marker_of_detection.resize(rig.size());
  std::vector<std::vector<Eigen::Vector2d>> pixels_of_marker;
  constexpr int kMaxAttempts = 100000;
  for (int attempt = 0; attempt < kMaxAttempts &&
                        static_cast<int>(scene.markers_in_rig.size()) < options.marker_count;
       ++attempt) {
    // A direction on the front of the unit sphere, mapped onto the ellipsoid.
    Eigen::Vector3d direction(uniform(rng), uniform(rng), uniform(rng));
    if (direction.norm() > 1 || direction.norm() < 1e-3) continue;
    direction.normalize();
    if (direction.z() < 0.2) continue;
    const Eigen::Vector3d point_in_face = options.semi_axes_mm.cwiseProduct(direction);
    const Eigen::Vector3d normal_in_face =
        direction.cwiseQuotient(options.semi_axes_mm).normalized();
    const Eigen::Vector3d point_in_rig = center_in_rig + rig_from_face_rotation * point_in_face;
    const Eigen::Vector3d normal_in_rig = rig_from_face_rotation * normal_in_face;
    const bool too_close =
        std::any_of(scene.markers_in_rig.begin(), scene.markers_in_rig.end(),
                    [&](const Eigen::Vector3d& other) {
                      return (other - point_in_rig).norm() < options.min_spacing_mm;
                    });
    if (too_close) continue;
    std::vector<Eigen::Vector2d> pixels(rig.size(), Eigen::Vector2d::Constant(NAN));
    std::vector<int> seen_by;
    for (int camera = 0; camera < rig.size(); ++camera) {
      const Camera& intrinsics = rig.cameras[camera];
      const Eigen::Vector3d to_camera = (intrinsics.CenterInRig() - point_in_rig).normalized();
      const std::optional<Eigen::Vector2d> pixel = intrinsics.Project(point_in_rig);
      if (!pixel || !intrinsics.IsInImage(*pixel) || normal_in_rig.dot(to_camera) < 0.15) continue;
      pixels[camera] = *pixel;
      seen_by.push_back(camera);
    }
    if (seen_by.size() < 2) continue;
    if (seen_by.size() >= 3 && unit(rng) < options.occluded_fraction) {
      const int hidden =
          seen_by[std::uniform_int_distribution<int>(0, static_cast<int>(seen_by.size()) - 1)(rng)];
      pixels[hidden] = Eigen::Vector2d::Constant(NAN);
      seen_by.erase(std::find(seen_by.begin(), seen_by.end(), hidden));
    }
    scene.markers_in_rig.push_back(point_in_rig);
    scene.view_count.push_back(static_cast<int>(seen_by.size()));
    pixels_of_marker.push_back(pixels);
  }
  if (static_cast<int>(scene.markers_in_rig.size()) < options.marker_count) {
    throw BadInput("face points scene", "cannot place " + std::to_string(options.marker_count) +
                                            " markers " + std::to_string(options.min_spacing_mm) +
                                            " mm apart where two cameras see them");
  }
  for (int camera = 0; camera < rig.size(); ++camera) {
    std::vector<int> markers;
    for (int marker = 0; marker < options.marker_count; ++marker) {
      if (pixels_of_marker[marker][camera].allFinite()) markers.push_back(marker);
    }
    // Detectors report blobs in image order, unrelated to marker identities.
    std::shuffle(markers.begin(), markers.end(), rng);
    for (const int marker : markers) {
      Eigen::Vector2d pixel = pixels_of_marker[marker][camera];
      if (options.noise_px > 0) pixel += Eigen::Vector2d(noise(rng), noise(rng));
      scene.pixels[camera].push_back(pixel);
      scene.marker_of_detection[camera].push_back(marker);
    }
  }
  return scene;
}

}  // namespace facecap
