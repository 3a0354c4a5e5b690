#include "facecap/face/marker_layout.h"

#include <Eigen/Geometry>
#include <iomanip>
#include <limits>
#include <set>

#include "facecap/face/yaml_fields.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {

std::optional<int> MarkerLayout::Find(const std::string& name) const {
  for (size_t i = 0; i < markers.size(); ++i) {
    if (markers[i].name == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::vector<int> MarkerLayout::Group(const std::string& group) const {
  std::vector<int> indices;
  for (size_t i = 0; i < markers.size(); ++i) {
    if (markers[i].group == group) indices.push_back(static_cast<int>(i));
  }
  return indices;
}

const std::vector<std::string>& MouthHexagonRoles() {
  static const std::vector<std::string> roles = {"upper_right", "upper_left",  "corner_left",
                                                 "lower_left",  "lower_right", "corner_right"};
  return roles;
}

Eigen::Vector3d MarkerPosition(const Mesh& mesh, const std::vector<Eigen::Vector3d>& vertices,
                               const Marker& marker) {
  const Eigen::Vector3i& tri = mesh.triangles[marker.triangle];
  return marker.barycentric[0] * vertices[tri[0]] + marker.barycentric[1] * vertices[tri[1]] +
         marker.barycentric[2] * vertices[tri[2]];
}

namespace {

// Closest point of triangle abc to p as barycentric coordinates (Ericson, Real-Time Collision
// Detection, 5.1.5): exact region tests, no iteration.
Eigen::Vector3d ClosestBarycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

}  // namespace

SurfacePoint NearestSurfacePoint(const Mesh& mesh, const Eigen::Vector3d& point) {
  SurfacePoint best;
  best.distance_mm = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    const Eigen::Vector3d& a = mesh.vertices[tri[0]];
    const Eigen::Vector3d& b = mesh.vertices[tri[1]];
    const Eigen::Vector3d& c = mesh.vertices[tri[2]];
    // Cheap reject: the triangle's bounding sphere around a.
    const double reach = std::max((b - a).norm(), (c - a).norm());
    if ((point - a).norm() - reach > best.distance_mm) continue;
    const Eigen::Vector3d bary = ClosestBarycentric(point, a, b, c);
    const double distance = (bary[0] * a + bary[1] * b + bary[2] * c - point).norm();
    if (distance < best.distance_mm) best = {static_cast<int>(t), bary, distance};
  }
  return best;
}

void CheckLayout(const MarkerLayout& layout, const Mesh& mesh, const std::string& where) {
  std::set<std::string> names;
  for (size_t i = 0; i < layout.markers.size(); ++i) {
    const Marker& m = layout.markers[i];
    const std::string at = where + ": marker " + std::to_string(i) + " '" + m.name + "'";
    if (m.name.empty()) throw BadInput(at, "has no name");
    if (!names.insert(m.name).second) throw BadInput(at, "name is used twice");
    if (m.group.empty()) throw BadInput(at + ": field 'group'", "is empty");
    if (!(m.diameter_mm > 0.0)) throw BadInput(at + ": field 'diameter_mm'", "must be > 0");
    if (m.triangle < 0 || m.triangle >= static_cast<int>(mesh.triangles.size())) {
      throw BadInput(at + ": field 'triangle'",
                     std::to_string(m.triangle) + " is not a triangle of the face mesh (it has " +
                         std::to_string(mesh.triangles.size()) + ")",
                     "a layout belongs to the mesh it was made on");
    }
    if (m.barycentric.minCoeff() < -1e-9 || std::abs(m.barycentric.sum() - 1.0) > 1e-9) {
      throw BadInput(at + ": field 'barycentric'", "must be >= 0 and sum to 1");
    }
  }
}

void WriteLayout(const MarkerLayout& layout, const std::filesystem::path& path) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << std::setprecision(17);
    out << "%YAML:1.0\n---\n";
    out << "# facecap marker layout: each marker sits on a face-mesh triangle at barycentric\n"
           "# coordinates (it moves with the skin); diameters in mm.\n";
    out << "markers:\n";
    for (const Marker& m : layout.markers) {
      out << "  - { name: " << m.name << ", group: " << m.group << ", role: " << m.role
          << ", diameter_mm: " << m.diameter_mm << ", triangle: " << m.triangle
          << ", barycentric: ";
      WriteVector3(out, m.barycentric);
      out << " }\n";
    }
  });
}

MarkerLayout ReadLayout(const std::filesystem::path& path) {
  cv::FileStorage storage = OpenYaml(path.string(), path.string());
  const cv::FileNode markers = storage["markers"];
  if (!markers.isSeq()) {
    throw BadInput(path.string() + ": field 'markers'", "must be a sequence of markers");
  }
  MarkerLayout layout;
  for (int i = 0; i < static_cast<int>(markers.size()); ++i) {
    const YamlFields fields(markers[i], path.string() + ": marker " + std::to_string(i));
    Marker marker;
    marker.name = fields.String("name");
    const YamlFields named(markers[i], fields.where() + " '" + marker.name + "'");
    marker.group = named.String("group");
    marker.role = named.String("role");
    marker.diameter_mm = named.Double("diameter_mm");
    marker.triangle = named.Int("triangle");
    marker.barycentric = named.Vector3("barycentric");
    layout.markers.push_back(marker);
  }
  return layout;
}

}  // namespace facecap
