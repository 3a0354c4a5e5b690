#include "facecap/sim/face_performer.h"

#include <Eigen/Geometry>
#include <fstream>
#include <sstream>

#include "facecap/face/expressions.h"
#include "facecap/face/face_rig_io.h"
#include "facecap/face/marker_layout.h"
#include "facecap/util/error.h"

namespace facecap {

FacePerformer::FacePerformer(FaceModel model)
    : model_(std::move(model)), deformer_(model_), names_(ContractionNames(model_.muscles)) {
  for (const Marker& marker : model_.layout.markers) {
    markers_.push_back({marker.name, marker.group, marker.role, marker.diameter_mm});
  }
}

Eigen::VectorXd FacePerformer::Expression(const std::string& name) const {
  return NamedExpression(model_.muscles, name);
}

PerformerShape FacePerformer::Deform(const Eigen::VectorXd& contractions) const {
  DeformedFace face = deformer_.Deform(contractions, DeformMode::kSequential);
  PerformerShape shape;
  shape.vertices = std::move(face.vertices);
  shape.vertex_normals = std::move(face.vertex_normals);
  shape.marker_positions = std::move(face.marker_positions);
  shape.marker_normals = std::move(face.marker_normals);
  // The sequential deformation turns the jaw's fully weighted vertices (the chin, the middle of
  // the lower lip) about the hinge by c times the full angle: the bone turns with them.
  const Jaw& jaw = model_.muscles.jaw;
  const double angle = contractions[MouthOpenIndex(model_.muscles)] * jaw.max_angle_rad;
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(angle, jaw.axis.normalized()).toRotationMatrix();
  shape.jaw_from_neutral_jaw = Rigid3(rotation, jaw.hinge_mm - rotation * jaw.hinge_mm);
  return shape;
}

void FacePerformer::WriteLayout(const std::filesystem::path& path) const {
  facecap::WriteLayout(model_.layout, path);
}

FaceModel LoadSimulatedFace(const std::filesystem::path& rig_path,
                            const std::filesystem::path& obj_path) {
  if (rig_path.empty() && obj_path.empty()) return DefaultFaceModel();
  if (rig_path.empty()) {
    throw BadInput("--face-obj", "needs --face", "a head mesh needs its face rig file");
  }
  if (!obj_path.empty()) return LoadFaceModel(obj_path, rig_path);
  // The default head with the user's muscles and markers.
  FaceModel model = DefaultFaceModel();
  std::ifstream in(rig_path);
  if (!in) throw BadInput(rig_path.string(), "cannot be opened", "check the face rig's path");
  std::ostringstream text;
  text << in.rdbuf();
  model.muscles = {};
  model.layout = {};
  ParseFaceRig(text.str(), rig_path.string(), model.neutral_mesh, model.muscles, model.layout);
  return model;
}

}  // namespace facecap
