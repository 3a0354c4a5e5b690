#include "facecap/face/mesh.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>

#include "facecap/face/default_head.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

fs::path TestDir() {
  const fs::path dir = fs::temp_directory_path() / ("facecap_mesh_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

TEST(ReadObj, ReadsEveryFaceFormAndTriangulatesPolygons) {
  const fs::path path = TestDir() / "forms.obj";
  std::ofstream(path) << "# a cube's bottom and a triangle\n"
                         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\n"
                         "vt 0 0\nvn 0 0 1\n"
                         "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
                         "f 1//1 2//1 5//1\n"
                         "f -5/1 -4/1 -1/1\n";
  const Mesh mesh = ReadObj(path);
  ASSERT_EQ(mesh.vertices.size(), 5u);
  ASSERT_EQ(mesh.triangles.size(), 4u);  // The quad as a fan of two.
  EXPECT_EQ(mesh.triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(mesh.triangles[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(mesh.triangles[2], Eigen::Vector3i(0, 1, 4));
  EXPECT_EQ(mesh.triangles[3], Eigen::Vector3i(0, 1, 4));  // Negative indices count back.
}

TEST(ReadObj, RejectsAnIndexWithoutVertexNamingFileAndLine) {
  const fs::path path = TestDir() / "bad.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nf 1 2 3\n";
  try {
    ReadObj(path);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(error.what()).find("bad.obj:3"), std::string::npos) << error.what();
  }
}

TEST(WriteObj, RoundTripsVerticesAndTrianglesExactly) {
  const Mesh head = MakeDefaultHeadMesh();
  const fs::path path = TestDir() / "head.obj";
  WriteObj(path, head, head.vertices,
           {{"m", Eigen::Vector3d(0, 0, 90), Eigen::Vector3d::UnitZ(), 3}});
  const Mesh read = ReadObj(path);
  // The disc adds its own vertices and triangles after the face's.
  ASSERT_GE(read.vertices.size(), head.vertices.size());
  for (size_t v = 0; v < head.vertices.size(); ++v) EXPECT_EQ(read.vertices[v], head.vertices[v]);
  for (size_t t = 0; t < head.triangles.size(); ++t) {
    EXPECT_EQ(read.triangles[t], head.triangles[t]);
  }
}

TEST(DefaultHead, IsClosedOrientedAndHumanSized) {
  const Mesh head = MakeDefaultHeadMesh();
  EXPECT_EQ(CountOpenOrMisorientedEdges(head), 0);
  EXPECT_GE(head.triangles.size(), 5000u);
  EXPECT_LE(head.triangles.size(), 30000u);
  Eigen::Vector3d low = head.vertices[0], high = low;
  for (const Eigen::Vector3d& v : head.vertices) {
    low = low.cwiseMin(v);
    high = high.cwiseMax(v);
  }
  EXPECT_NEAR(high.x() - low.x(), 150.0, 10.0);  // Width.
  EXPECT_NEAR(high.y() - low.y(), 230.0, 10.0);  // Chin to crown.
  // Outward orientation: the enclosed volume (divergence theorem) is positive and about that of
  // an ellipsoid of the head's size.
  double volume = 0.0;
  for (const Eigen::Vector3i& t : head.triangles) {
    volume += head.vertices[t[0]].dot(head.vertices[t[1]].cross(head.vertices[t[2]])) / 6.0;
  }
  const double ellipsoid = 4.0 / 3.0 * M_PI * 75.0 * 117.0 * 95.0;
  EXPECT_GT(volume, 0.7 * ellipsoid);
  EXPECT_LT(volume, 1.2 * ellipsoid);
  // The nose is the front-most point, on the mid-line below the eyes.
  const auto nose = std::max_element(head.vertices.begin(), head.vertices.end(),
                                     [](const auto& a, const auto& b) { return a.z() < b.z(); });
  EXPECT_NEAR(nose->x(), 0.0, 1.0);
  EXPECT_LT(nose->y(), -20.0);
  EXPECT_GT(nose->y(), DefaultHeadShape::kLipLineY);
  // Every triangle has a normal.
  for (size_t t = 0; t < head.triangles.size(); ++t) {
    ASSERT_GT(TriangleNormal(head, head.vertices, static_cast<int>(t)).norm(), 0.5) << t;
  }
}

}  // namespace
}  // namespace facecap
