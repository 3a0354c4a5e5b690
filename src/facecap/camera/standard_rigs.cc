#include "facecap/camera/standard_rigs.h"

#include <cmath>
#include <numbers>

#include "facecap/util/error.h"

namespace facecap {
namespace {

// A camera at `center_in_scene` looking at `target_in_scene`, image up along scene -y
// (OpenCV axes: y down).
Rigid3 LookAt(const Eigen::Vector3d& center_in_scene, const Eigen::Vector3d& target_in_scene) {
  const Eigen::Vector3d forward = (target_in_scene - center_in_scene).normalized();
  const Eigen::Vector3d right = Eigen::Vector3d::UnitY().cross(forward).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d cam_from_scene_rotation;
  cam_from_scene_rotation.row(0) = right;
  cam_from_scene_rotation.row(1) = down;
  cam_from_scene_rotation.row(2) = forward;
  return Rigid3(cam_from_scene_rotation, -(cam_from_scene_rotation * center_in_scene));
}

Camera MakeCamera(int index, const Rigid3& cam_from_scene, const StandardRigOptions& options) {
  Camera camera;
  camera.name = "cam" + std::to_string(index);
  camera.image_width = options.image_width;
  camera.image_height = options.image_height;
  // Lenses and sensors are never exactly alike: small per-camera differences.
  camera.fx = options.focal_px * (1.0 + 0.004 * index);
  camera.fy = camera.fx * 1.001;
  camera.cx = 0.5 * (options.image_width - 1) + 3.0 * ((index % 3) - 1);
  camera.cy = 0.5 * (options.image_height - 1) - 2.0 * ((index % 2) - 0.5);
  if (options.distortion) {
    camera.distortion = {-0.08 - 0.01 * (index % 3), 0.05, 0.0004 * (index % 2), -0.0003, 0.0};
  }
  camera.cam_from_rig = cam_from_scene;
  return camera;
}

// Re-expresses scene poses in camera 0's frame, the rig frame.
Rig RigFromScenePoses(const std::vector<Rigid3>& cams_from_scene,
                      const StandardRigOptions& options) {
  Rig rig;
  const Rigid3 scene_from_rig = cams_from_scene.front().Inverse();
  for (size_t i = 0; i < cams_from_scene.size(); ++i) {
    rig.cameras.push_back(
        MakeCamera(static_cast<int>(i), cams_from_scene[i] * scene_from_rig, options));
  }
  return rig;
}

}  // namespace

void StandardRigOptions::Check() const {
  if (image_width < 16 || image_height < 16) {
    throw BadInput("--resolution", "the image must be at least 16x16 pixels");
  }
  if (!(focal_px > 0)) throw BadInput("focal length", "must be > 0");
  if (!(face_distance_mm > 100)) throw BadInput("face distance", "must be > 100 mm");
}

Rig MakePaperRig(const StandardRigOptions& options) {
  options.Check();
  // Scene frame: origin at the midpoint of A and B, y down, z toward the face.
  const Eigen::Vector3d target(0, 0, options.face_distance_mm);
  return RigFromScenePoses(
      {LookAt(Eigen::Vector3d(-200, 0, 0), target), LookAt(Eigen::Vector3d(200, 0, 0), target),
       LookAt(Eigen::Vector3d(0, -200, 0), target)},
      options);
}

Rig MakeArcRig(int count, const StandardRigOptions& options) {
  options.Check();
  if (count < 2) throw BadInput("--cameras", "a rig needs at least 2 cameras");
  const Eigen::Vector3d target(0, 0, options.face_distance_mm);
  const double span_rad = std::min(100.0, 28.0 * (count - 1)) * std::numbers::pi / 180.0;
  std::vector<Rigid3> cams_from_scene;
  for (int i = 0; i < count; ++i) {
    const double angle = -0.5 * span_rad + span_rad * i / (count - 1);
    const Eigen::Vector3d center(options.face_distance_mm * std::sin(angle),
                                 i % 2 == 1 ? -150.0 : 0.0,
                                 options.face_distance_mm * (1.0 - std::cos(angle)));
    cams_from_scene.push_back(LookAt(center, target));
  }
  return RigFromScenePoses(cams_from_scene, options);
}

Eigen::Vector3d StandardRigTargetInRig(const Rig& rig, const StandardRigOptions& options) {
  // Every camera aims at the target: it is where the optical axes of cameras 0 and 1 meet.
  const Camera& first = rig.cameras.front();
  const Camera& second = rig.cameras.at(1);
  const Eigen::Vector3d c0 = first.CenterInRig(), d0 = first.OpticalAxisInRig();
  const Eigen::Vector3d c1 = second.CenterInRig(), d1 = second.OpticalAxisInRig();
  const Eigen::Vector3d w = c0 - c1;
  const double a = d0.dot(d0), b = d0.dot(d1), c = d1.dot(d1), d = d0.dot(w), e = d1.dot(w);
  const double denominator = a * c - b * b;
  if (std::abs(denominator) < 1e-12) return c0 + options.face_distance_mm * d0;
  const double s = (b * e - c * d) / denominator;
  return c0 + s * d0;
}

}  // namespace facecap
