#include "facecap/sim/sphere_performer.h"

#include <cmath>
#include <numbers>

#include "facecap/util/error.h"

namespace facecap {

namespace {
constexpr double kRadiusMm = 90;
constexpr double kJawDropMm = 15;  // How far the jaw lowers the lower face at mouth_open 1.

// Unit direction from the centre at azimuth (toward the subject's left, deg) and elevation
// (up, deg), 0/0 being straight out of the face (+z).
Eigen::Vector3d Direction(double azimuth_deg, double elevation_deg) {
  const double a = azimuth_deg * std::numbers::pi / 180, e = elevation_deg * std::numbers::pi / 180;
  return {std::cos(e) * std::sin(a), std::sin(e), std::cos(e) * std::cos(a)};
}
}  // namespace

int Performer::ContractionIndex(const std::string& name) const {
  const std::vector<std::string>& names = contraction_names();
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

SpherePerformer::SpherePerformer(int rings) {
  const int segments = 2 * rings;
  for (int i = 0; i <= rings; ++i) {
    const double polar = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double azimuth = 2 * std::numbers::pi * j / segments;
      vertices_.push_back(kRadiusMm * Eigen::Vector3d(std::sin(polar) * std::sin(azimuth),
                                                      std::cos(polar),
                                                      std::sin(polar) * std::cos(azimuth)));
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const int a = i * segments + j, b = i * segments + (j + 1) % segments;
      const int c = a + segments, d = b + segments;
      if (i > 0) triangles_.emplace_back(a, c, b);
      if (i < rings - 1) triangles_.emplace_back(b, c, d);
    }
  }
  auto add = [&](const std::string& name, const std::string& group, const std::string& role,
                 double azimuth, double elevation, double diameter) {
    markers_.push_back({name, group, role, diameter});
    marker_directions_.push_back(Direction(azimuth, elevation));
  };
  for (int k = 0; k < 6; ++k) add("rigid_" + std::to_string(k), "rigid", "", -25 + 10 * k, 30, 6);
  for (const auto& [side, sign] : {std::pair{"left", 1.0}, std::pair{"right", -1.0}}) {
    const std::string group = std::string("eye_") + side;
    add(group + "_inner", group, "inner_canthus", sign * 10, 0, 5);
    add(group + "_outer", group, "outer_canthus", sign * 32, 0, 5);
    add(group + "_upper", group, "upper_lid", sign * 21, 6, 4);
    add(group + "_lower", group, "lower_lid", sign * 21, -6, 4);
    add(std::string("cheek_") + side, std::string("cheek_") + side, "", sign * 40, -20, 6);
  }
  add("mouth_upper_right", "mouth", "upper_right", -7, -32, 5);
  add("mouth_upper_left", "mouth", "upper_left", 7, -32, 5);
  add("mouth_corner_left", "mouth", "corner_left", 18, -37, 5);
  add("mouth_lower_left", "mouth", "lower_left", 7, -42, 5);
  add("mouth_lower_right", "mouth", "lower_right", -7, -42, 5);
  add("mouth_corner_right", "mouth", "corner_right", -18, -37, 5);
  add("chin", "chin", "", 0, -55, 6);
  names_ = {"smile_left", "smile_right", "mouth_open", "eyelid_left", "eyelid_right"};
}

Eigen::VectorXd SpherePerformer::Expression(const std::string& name) const {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(5);
  if (name == "happiness")
    c << 1, 1, 0, 0, 0;
  else if (name == "surprise")
    c << 0, 0, 0.6, 0, 0;
  else if (name == "anger")
    c << -0.2, -0.2, 0, 0.3, 0.3;
  else if (name == "sadness")
    c << -0.25, -0.25, 0, 0.2, 0.2;
  else if (name != "neutral")
    throw BadInput("expression '" + name + "'", "unknown to the sphere head");
  return c;
}

Eigen::Vector3d SpherePerformer::Displace(const Eigen::Vector3d& point,
                                          const Eigen::VectorXd& c) const {
  Eigen::Vector3d moved = point;
  const Eigen::Vector3d direction = point.normalized();
  // Smiles: points near a mouth corner move up and out, fading over 20 mm.
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d corner = kRadiusMm * Direction(side == 0 ? 18 : -18, -37);
    const double weight = std::exp(-(point - corner).squaredNorm() / (2 * 12.0 * 12.0));
    moved += c[side] * weight * Eigen::Vector3d(side == 0 ? 5 : -5, 6, 0);
  }
  // Jaw: the face below the lip line (elevation -37 deg) lowers by up to kJawDropMm.
  const double elevation = std::asin(std::clamp(direction.y(), -1.0, 1.0)) * 180 / std::numbers::pi;
  const double jaw =
      std::clamp((-37 - elevation) / 4 + 0.5, 0.0, 1.0) * (direction.z() > 0 ? 1 : 0);
  moved.y() -= kJawDropMm * c[2] * jaw;
  // Eyelids: the lid markers move toward the eye's centre line.
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d eye = kRadiusMm * Direction(side == 0 ? 21 : -21, 0);
    const double weight = std::exp(-(point - eye).squaredNorm() / (2 * 10.0 * 10.0));
    moved.y() -= c[3 + side] * weight * (point.y() - eye.y()) * 0.8;
  }
  return moved;
}

PerformerShape SpherePerformer::Deform(const Eigen::VectorXd& contractions) const {
  if (contractions.size() != 5) throw BadInput("contractions", "the sphere head has 5 entries");
  PerformerShape shape;
  shape.vertices.reserve(vertices_.size());
  for (const Eigen::Vector3d& vertex : vertices_)
    shape.vertices.push_back(Displace(vertex, contractions));
  // Normals of the sphere stay nearly radial under these small displacements.
  for (const Eigen::Vector3d& vertex : vertices_)
    shape.vertex_normals.push_back(vertex.normalized());
  for (const Eigen::Vector3d& direction : marker_directions_) {
    shape.marker_positions.push_back(Displace(kRadiusMm * direction, contractions));
    shape.marker_normals.push_back(direction);
  }
  shape.jaw_from_neutral_jaw.translation = Eigen::Vector3d(0, -kJawDropMm * contractions[2], 0);
  return shape;
}

}  // namespace facecap
