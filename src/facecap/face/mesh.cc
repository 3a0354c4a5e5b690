#include "facecap/face/mesh.h"

#include <Eigen/Geometry>
#include <charconv>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {

Eigen::Vector3d TriangleNormal(const Mesh& mesh, const std::vector<Eigen::Vector3d>& vertices,
                               int t) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  const Eigen::Vector3d n =
      (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]);
  const double norm = n.norm();
  return norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
}

std::vector<Eigen::Vector3d> VertexNormals(const Mesh& mesh,
                                           const std::vector<Eigen::Vector3d>& vertices) {
  std::vector<Eigen::Vector3d> normals(vertices.size(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    // The unnormalised cross product weighs each face by its area.
    const Eigen::Vector3d n =
        (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]);
    for (int k = 0; k < 3; ++k) normals[tri[k]] += n;
  }
  for (Eigen::Vector3d& n : normals) {
    const double norm = n.norm();
    if (norm > 0.0) n /= norm;
  }
  return normals;
}

int CountOpenOrMisorientedEdges(const Mesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{tri[k], tri[(k + 1) % 3]}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
  }
  return bad;
}

namespace {

std::string Where(const std::filesystem::path& path, int line) {
  return path.string() + ":" + std::to_string(line);
}

double ParseDouble(const std::string& token, const std::filesystem::path& path, int line) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size() || !std::isfinite(value)) {
    throw BadInput(Where(path, line), "'" + token + "' is not a finite number");
  }
  return value;
}

}  // namespace

Mesh ReadObj(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw BadInput(path.string(), "cannot be opened", "check the OBJ file's path");
  Mesh mesh;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    std::istringstream words(text);
    std::string key;
    if (!(words >> key)) continue;
    if (key == "v") {
      Eigen::Vector3d v;
      for (int k = 0; k < 3; ++k) {
        std::string token;
        if (!(words >> token)) throw BadInput(Where(path, line), "a vertex needs x y z");
        v[k] = ParseDouble(token, path, line);
      }
      mesh.vertices.push_back(v);
    } else if (key == "f") {
      std::vector<int> polygon;
      std::string token;
      while (words >> token) {
        // The vertex index is what precedes the first '/'; texture and normal indices are
        // ignored because normals are recomputed from the geometry.
        const std::string index_text = token.substr(0, token.find('/'));
        int index = 0;
        const auto [end, error] =
            std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
        if (error != std::errc() || end != index_text.data() + index_text.size() || index == 0) {
          throw BadInput(Where(path, line), "'" + token + "' is not a face vertex index");
        }
        const int count = static_cast<int>(mesh.vertices.size());
        const int zero_based = index > 0 ? index - 1 : count + index;
        if (zero_based < 0 || zero_based >= count) {
          throw BadInput(Where(path, line),
                         "vertex index " + std::to_string(index) + " refers to no vertex",
                         "faces may only use vertices defined before them");
        }
        polygon.push_back(zero_based);
      }
      if (polygon.size() < 3) throw BadInput(Where(path, line), "a face needs 3 or more vertices");
      for (size_t k = 1; k + 1 < polygon.size(); ++k) {
        mesh.triangles.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
      }
    }
  }
  if (mesh.triangles.empty()) throw BadInput(path.string(), "holds no faces");
  return mesh;
}

void WriteObj(const std::filesystem::path& path, const Mesh& mesh,
              const std::vector<Eigen::Vector3d>& vertices, const std::vector<ObjDisc>& discs) {
  const std::vector<Eigen::Vector3d> normals = VertexNormals(mesh, vertices);
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << std::setprecision(17);
    out << "# facecap face, face frame (x subject's left, y up, z out of the face), mm\n";
    out << "o face\n";
    for (const Eigen::Vector3d& v : vertices)
      out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    for (const Eigen::Vector3d& n : normals)
      out << "vn " << n.x() << ' ' << n.y() << ' ' << n.z() << '\n';
    for (const Eigen::Vector3i& t : mesh.triangles) {
      out << "f";
      for (int k = 0; k < 3; ++k) out << ' ' << t[k] + 1 << "//" << t[k] + 1;
      out << '\n';
    }
    int next_vertex = static_cast<int>(vertices.size()) + 1;
    int next_normal = static_cast<int>(normals.size()) + 1;
    constexpr int kSegments = 16;
    for (const ObjDisc& disc : discs) {
      out << "o " << disc.name << '\n';
      const Eigen::Vector3d n = disc.normal.normalized();
      const Eigen::Vector3d u = n.unitOrthogonal();
      const Eigen::Vector3d w = n.cross(u);
      // Lifted 0.2 mm off the skin so that viewers do not z-fight the disc with the face.
      const Eigen::Vector3d center = disc.center + 0.2 * n;
      out << "v " << center.x() << ' ' << center.y() << ' ' << center.z() << '\n';
      for (int k = 0; k < kSegments; ++k) {
        const double a = 2.0 * M_PI * k / kSegments;
        const Eigen::Vector3d p = center + disc.radius_mm * (std::cos(a) * u + std::sin(a) * w);
        out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
      }
      out << "vn " << n.x() << ' ' << n.y() << ' ' << n.z() << '\n';
      for (int k = 0; k < kSegments; ++k) {
        const int a = next_vertex + 1 + k;
        const int b = next_vertex + 1 + (k + 1) % kSegments;
        out << "f " << next_vertex << "//" << next_normal << ' ' << a << "//" << next_normal << ' '
            << b << "//" << next_normal << '\n';
      }
      next_vertex += kSegments + 1;
      ++next_normal;
    }
  });
}

}  // namespace facecap
