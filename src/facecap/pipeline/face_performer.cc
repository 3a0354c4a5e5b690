#include "facecap/pipeline/face_performer.h"

#include "facecap/face/expressions.h"

namespace facecap {

FacePerformer::FacePerformer(const FaceModel& model)
    : model_(model),
      deformer_(model),
      triangles_(model.neutral_mesh.triangles),
      names_(ContractionNames(model.muscles)) {
  for (const Marker& marker : model.layout.markers) {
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
  return shape;
}

}  // namespace facecap
