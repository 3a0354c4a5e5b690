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

FaceDeformer::FaceDeformer(const FaceModel& model) : model_(model) {
  const std::vector<Eigen::Vector3d>& neutral = model.neutral_mesh.vertices;
  const int n = static_cast<int>(neutral.size());
  const MuscleRig& rig = model.muscles;
  for (const LinearMuscle& muscle : rig.muscles) {
    Influence influence;
    std::vector<int> reach;
    for (int v = 0; v < n; ++v) {
      const Eigen::Vector3d d = WatersDisplacement(muscle, neutral[v]);
      if (d.squaredNorm() > 0.0) {
        influence.vertices.push_back(v);
        influence.unit_displacements.push_back(d);
      }
      if ((neutral[v] - muscle.attachment_mm).norm() <=
          muscle.falloff_end_mm + kSequentialReachMarginMm) {
        reach.push_back(v);
      }
    }
    linear_.push_back(std::move(influence));
    reach_.push_back(std::move(reach));
  }

  Turn jaw{rig.jaw.hinge_mm, rig.jaw.axis.normalized(), {}, {}};
  for (int v = 0; v < n; ++v) {
    const double w = JawWeight(rig.jaw, neutral[v]);
    if (w > 0.0) {
      jaw.vertices.push_back(v);
      jaw.unit_angles.push_back(w * rig.jaw.max_angle_rad);
    }
  }
  turns_.push_back(std::move(jaw));
  for (const Eyelid* lid : {&rig.eyelid_left, &rig.eyelid_right}) {
    // EyelidAngle raises phi = atan2(q_y, q_z) for positive angles: a turn about -x.
    Turn turn{lid->center_mm, -Eigen::Vector3d::UnitX(), {}, {}};
    for (int v = 0; v < n; ++v) {
      const double angle = EyelidAngle(*lid, neutral[v]);
      if (angle != 0.0) {
        turn.vertices.push_back(v);
        turn.unit_angles.push_back(angle);
      }
    }
    turns_.push_back(std::move(turn));
  }
  for (const Turn& turn : turns_) {
    Influence influence;
    influence.vertices = turn.vertices;
    for (size_t k = 0; k < turn.vertices.size(); ++k) {
      const Eigen::Vector3d& p = neutral[turn.vertices[k]];
      influence.unit_displacements.push_back(Rotate(p, turn.point, turn.axis, turn.unit_angles[k]) -
                                             p);
    }
    linear_.push_back(std::move(influence));
  }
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

std::vector<Eigen::Vector3d> FaceDeformer::DeformVertices(const Eigen::VectorXd& contractions,
                                                          DeformMode mode) const {
  CheckSize(contractions);
  std::vector<Eigen::Vector3d> vertices = model_.neutral_mesh.vertices;
  const int muscle_count = static_cast<int>(model_.muscles.muscles.size());
  if (mode == DeformMode::kLinear) {
    for (size_t j = 0; j < linear_.size(); ++j) {
      const double c = contractions[static_cast<int>(j)];
      if (c == 0.0) continue;
      const Influence& influence = linear_[j];
      for (size_t k = 0; k < influence.vertices.size(); ++k) {
        vertices[influence.vertices[k]] += c * influence.unit_displacements[k];
      }
    }
    return vertices;
  }
  for (int j = 0; j < muscle_count; ++j) {
    const double c = contractions[j];
    if (c == 0.0) continue;
    const LinearMuscle& muscle = model_.muscles.muscles[j];
    for (int v : reach_[j]) vertices[v] += c * WatersDisplacement(muscle, vertices[v]);
  }
  for (size_t t = 0; t < turns_.size(); ++t) {
    const double c = contractions[muscle_count + static_cast<int>(t)];
    if (c == 0.0) continue;
    const Turn& turn = turns_[t];
    for (size_t k = 0; k < turn.vertices.size(); ++k) {
      Eigen::Vector3d& p = vertices[turn.vertices[k]];
      p = Rotate(p, turn.point, turn.axis, c * turn.unit_angles[k]);
    }
  }
  return vertices;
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
