#pragma once

// A triangle mesh of a head in the face frame (BRIEF: origin at the head's centre at eye level,
// x toward the subject's left, y up, z out through the nose; millimetres), and OBJ I/O so users
// can bring their own head.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace facecap {

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;   // Face frame, mm.
  std::vector<Eigen::Vector3i> triangles;  // Vertex indices, counter-clockwise seen from outside.
};

// Unit normal of triangle t for the given vertex positions (which may be a deformed copy of
// mesh.vertices); zero for a degenerate triangle.
Eigen::Vector3d TriangleNormal(const Mesh& mesh, const std::vector<Eigen::Vector3d>& vertices,
                               int t);

// Area-weighted vertex normals for the given vertex positions.
std::vector<Eigen::Vector3d> VertexNormals(const Mesh& mesh,
                                           const std::vector<Eigen::Vector3d>& vertices);

// Edges used by exactly one triangle or in the same direction twice: zero for a closed,
// consistently oriented (watertight) mesh.
int CountOpenOrMisorientedEdges(const Mesh& mesh);

// Reads `v` and `f` lines (any of the forms v, v/vt, v//vn, v/vt/vn, negative indices allowed);
// polygons are triangulated as fans; other lines are ignored. Throws facecap::Error
// (kBadInput) naming the file and line.
Mesh ReadObj(const std::filesystem::path& path);

// A disc drawn into an OBJ (a marker seen in a 3-D viewer): centre, normal, radius.
struct ObjDisc {
  std::string name;
  Eigen::Vector3d center;
  Eigen::Vector3d normal;
  double radius_mm = 3.0;
};

// Writes the mesh (with `vn` vertex normals) as object "face" and each disc as its own object,
// atomically; doubles with 17 significant digits.
void WriteObj(const std::filesystem::path& path, const Mesh& mesh,
              const std::vector<Eigen::Vector3d>& vertices, const std::vector<ObjDisc>& discs = {});

}  // namespace facecap
