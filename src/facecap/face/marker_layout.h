#pragma once

// The marker layout (layout.yaml): named round markers stuck on the skin. Each lies on a mesh
// triangle at fixed barycentric coordinates, so it moves with the skin when the face deforms.
//
// layout.yaml (OpenCV FileStorage YAML): a top-level sequence `markers`, one map per marker with
// name, group, role, diameter_mm, triangle (index into the face mesh) and barycentric ([3]).
// Groups: rigid (head pose), eye_left, eye_right, mouth, brow_*, forehead_*, cheek_*,
// nasolabial_*, nose, chin, jaw. Eye roles: inner_canthus, outer_canthus, upper_lid, lower_lid.
// Mouth roles, in the order of the paper's hexagon A..F (Fig. 5, corners at C and F):
// upper_right, upper_left, corner_left, lower_left, lower_right, corner_right.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "facecap/face/mesh.h"

namespace facecap {

struct Marker {
  std::string name;
  std::string group;
  std::string role;
  double diameter_mm = 6.0;
  int triangle = 0;
  Eigen::Vector3d barycentric = Eigen::Vector3d(1.0, 0.0, 0.0);
};

struct MarkerLayout {
  std::vector<Marker> markers;

  // Index of the marker called `name`, if any.
  std::optional<int> Find(const std::string& name) const;
  // Indices of the markers of `group`, in layout order.
  std::vector<int> Group(const std::string& group) const;
};

// The mouth roles in the order of the paper's hexagon A, B, C, D, E, F.
const std::vector<std::string>& MouthHexagonRoles();

// Position of a marker on the surface given by `vertices` (neutral or deformed).
Eigen::Vector3d MarkerPosition(const Mesh& mesh, const std::vector<Eigen::Vector3d>& vertices,
                               const Marker& marker);

// Nearest point of the mesh surface to `point`: triangle, barycentric coordinates, distance.
struct SurfacePoint {
  int triangle = -1;
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
  double distance_mm = 0.0;
};
SurfacePoint NearestSurfacePoint(const Mesh& mesh, const Eigen::Vector3d& point);

// Throws facecap::Error (kBadInput) naming `where` and the marker when a name is empty or used
// twice, a diameter is not positive, a triangle is not in `mesh` or barycentric coordinates are
// negative or do not sum to 1.
void CheckLayout(const MarkerLayout& layout, const Mesh& mesh, const std::string& where);

// Writes atomically with 17 significant digits: ReadLayout gives back exactly the same layout.
void WriteLayout(const MarkerLayout& layout, const std::filesystem::path& path);
// Reads a layout; throws facecap::Error (kBadInput) naming the file, marker and field.
MarkerLayout ReadLayout(const std::filesystem::path& path);

}  // namespace facecap
