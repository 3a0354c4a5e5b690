#include "facecap/face/deformation.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <limits>

#include "facecap/util/error.h"

namespace facecap {
namespace {

// A vertex moved out of a muscle's zone in the neutral face may move into it after earlier
// muscles acted; in sequential mode each muscle therefore considers every vertex this much
// beyond its fall-off end (no muscle moves the skin farther than this).
constexpr double kSequentialReachMarginMm = 15.0;

Eigen::Vector3d Rotate(const Eigen::Vector3d& p, const Eigen::Vector3d& point,
                       const Eigen::Vector3d& axis, double angle) {
  return point + Eigen::AngleAxisd(angle, axis) * (p - point);
}

}  // namespace

FaceDeformer::Part FaceDeformer::MakePart(const FaceModel& model, std::vector<int> vertices) {
  const std::vector<Eigen::Vector3d>& neutral = model.neutral_mesh.vertices;
  const int n = static_cast<int>(vertices.size());
  const MuscleRig& rig = model.muscles;
  Part part;
  part.vertices = std::move(vertices);
  for (const int v : part.vertices) part.neutral_mm.push_back(neutral[v]);
  const auto neutral_at = [&](int k) -> const Eigen::Vector3d& { return part.neutral_mm[k]; };
  for (const LinearMuscle& muscle : rig.muscles) {
    Influence influence;
    std::vector<int> reach;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d d = WatersDisplacement(muscle, neutral_at(k));
      if (d.squaredNorm() > 0.0) {
        influence.vertices.push_back(k);
        influence.unit_displacements.push_back(d);
      }
      if ((neutral_at(k) - muscle.attachment_mm).norm() <=
          muscle.falloff_end_mm + kSequentialReachMarginMm) {
        reach.push_back(k);
      }
    }
    part.linear.push_back(std::move(influence));
    part.reach.push_back(std::move(reach));
  }

  Turn jaw{rig.jaw.hinge_mm, rig.jaw.axis.normalized(), {}, {}};
  for (int k = 0; k < n; ++k) {
    const double w = JawWeight(rig.jaw, neutral_at(k));
    if (w > 0.0) {
      jaw.vertices.push_back(k);
      jaw.unit_angles.push_back(w * rig.jaw.max_angle_rad);
    }
  }
  part.turns.push_back(std::move(jaw));
  for (const Eyelid* lid : {&rig.eyelid_left, &rig.eyelid_right}) {
    // EyelidAngle raises phi = atan2(q_y, q_z) for positive angles: a turn about -x.
    Turn turn{lid->center_mm, -Eigen::Vector3d::UnitX(), {}, {}};
    for (int k = 0; k < n; ++k) {
      const double angle = EyelidAngle(*lid, neutral_at(k));
      if (angle != 0.0) {
        turn.vertices.push_back(k);
        turn.unit_angles.push_back(angle);
      }
    }
    part.turns.push_back(std::move(turn));
  }
  for (const Turn& turn : part.turns) {
    Influence influence;
    influence.vertices = turn.vertices;
    for (size_t i = 0; i < turn.vertices.size(); ++i) {
      const Eigen::Vector3d& p = neutral_at(turn.vertices[i]);
      influence.unit_displacements.push_back(Rotate(p, turn.point, turn.axis, turn.unit_angles[i]) -
                                             p);
    }
    part.linear.push_back(std::move(influence));
  }
  return part;
}

FaceDeformer::FaceDeformer(const FaceModel& model) : model_(model) {
  for (const LinearMuscle& muscle : model.muscles.muscles) muscle_fields_.emplace_back(muscle);
  std::vector<int> all(model.neutral_mesh.vertices.size());
  for (size_t v = 0; v < all.size(); ++v) all[v] = static_cast<int>(v);
  mesh_ = MakePart(model, std::move(all));

  std::vector<int> corners;  // Mesh vertices of the markers' triangles, each once.
  std::vector<int> local_of_vertex(model.neutral_mesh.vertices.size(), -1);
  for (const Marker& marker : model.layout.markers) {
    const Eigen::Vector3i& triangle = model.neutral_mesh.triangles[marker.triangle];
    Eigen::Vector3i local;
    for (int corner = 0; corner < 3; ++corner) {
      int& k = local_of_vertex[triangle[corner]];
      if (k < 0) {
        k = static_cast<int>(corners.size());
        corners.push_back(triangle[corner]);
      }
      local[corner] = k;
    }
    marker_corners_.push_back(local);
  }
  marker_triangles_ = MakePart(model, std::move(corners));
}

void FaceDeformer::CheckSize(const Eigen::VectorXd& contractions) const {
  const int expected = ContractionCount(model_.muscles);
  if (contractions.size() != expected) {
    throw BadInput("contractions",
                   "has " + std::to_string(contractions.size()) + " entries, the face rig needs " +
                       std::to_string(expected),
                   "one per muscle, then mouth_open, eyelid_left, eyelid_right");
  }
}

std::vector<Eigen::Vector3d> FaceDeformer::DeformPart(const Part& part,
                                                      const Eigen::VectorXd& contractions,
                                                      DeformMode mode) const {
  CheckSize(contractions);
  std::vector<Eigen::Vector3d> vertices = part.neutral_mm;
  const int muscle_count = static_cast<int>(model_.muscles.muscles.size());
  if (mode == DeformMode::kLinear) {
    for (size_t j = 0; j < part.linear.size(); ++j) {
      const double c = contractions[static_cast<int>(j)];
      if (c == 0.0) continue;
      const Influence& influence = part.linear[j];
      for (size_t k = 0; k < influence.vertices.size(); ++k) {
        vertices[influence.vertices[k]] += c * influence.unit_displacements[k];
      }
    }
    return vertices;
  }
  for (int j = 0; j < muscle_count; ++j) {
    const double c = contractions[j];
    if (c == 0.0) continue;
    const WatersField& field = muscle_fields_[j];
    for (int k : part.reach[j]) vertices[k] += c * field.Displacement(vertices[k]);
  }
  for (size_t t = 0; t < part.turns.size(); ++t) {
    const double c = contractions[muscle_count + static_cast<int>(t)];
    if (c == 0.0) continue;
    const Turn& turn = part.turns[t];
    for (size_t k = 0; k < turn.vertices.size(); ++k) {
      Eigen::Vector3d& p = vertices[turn.vertices[k]];
      p = Rotate(p, turn.point, turn.axis, c * turn.unit_angles[k]);
    }
  }
  return vertices;
}

std::vector<Eigen::Vector3d> FaceDeformer::DeformVertices(const Eigen::VectorXd& contractions,
                                                          DeformMode mode) const {
  return DeformPart(mesh_, contractions, mode);
}

std::vector<Eigen::Vector3d> FaceDeformer::DeformMarkers(const Eigen::VectorXd& contractions,
                                                         DeformMode mode) const {
  const std::vector<Eigen::Vector3d> corners = DeformPart(marker_triangles_, contractions, mode);
  std::vector<Eigen::Vector3d> markers;
  markers.reserve(marker_corners_.size());
  for (size_t m = 0; m < marker_corners_.size(); ++m) {
    const Eigen::Vector3d& b = model_.layout.markers[m].barycentric;
    const Eigen::Vector3i& k = marker_corners_[m];
    markers.push_back(b[0] * corners[k[0]] + b[1] * corners[k[1]] + b[2] * corners[k[2]]);
  }
  return markers;
}

DeformedFace FaceDeformer::Deform(const Eigen::VectorXd& contractions, DeformMode mode) const {
  DeformedFace face;
  face.vertices = DeformVertices(contractions, mode);
  face.vertex_normals = VertexNormals(model_.neutral_mesh, face.vertices);
  for (const Marker& marker : model_.layout.markers) {
    face.marker_positions.push_back(MarkerPosition(model_.neutral_mesh, face.vertices, marker));
    const Eigen::Vector3d normal =
        MarkerPosition(model_.neutral_mesh, face.vertex_normals, marker).normalized();
    face.marker_normals.push_back(normal);
  }
  return face;
}

DeformedFace Deform(const FaceModel& model, const Eigen::VectorXd& contractions, DeformMode mode) {
  return FaceDeformer(model).Deform(contractions, mode);
}

Eigen::MatrixXd MarkerBasis(const FaceModel& model) {
  const FaceDeformer deformer(model);
  const int columns = MouthOpenIndex(model.muscles) + 1;
  const int markers = static_cast<int>(model.layout.markers.size());
  const std::vector<Eigen::Vector3d>& neutral = model.neutral_mesh.vertices;
  Eigen::MatrixXd basis(3 * markers, columns);
  for (int j = 0; j < columns; ++j) {
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(ContractionCount(model.muscles));
    unit[j] = 1.0;
    const std::vector<Eigen::Vector3d> moved = deformer.DeformVertices(unit, DeformMode::kLinear);
    for (int i = 0; i < markers; ++i) {
      const Marker& marker = model.layout.markers[i];
      basis.block<3, 1>(3 * i, j) = MarkerPosition(model.neutral_mesh, moved, marker) -
                                    MarkerPosition(model.neutral_mesh, neutral, marker);
    }
  }
  return basis;
}

double ConditionNumber(const Eigen::MatrixXd& matrix) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(matrix);
  const Eigen::VectorXd& s = svd.singularValues();
  if (s.size() == 0 || s[s.size() - 1] <= 0.0) return std::numeric_limits<double>::infinity();
  return s[0] / s[s.size() - 1];
}

}  // namespace facecap
