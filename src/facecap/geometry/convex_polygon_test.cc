#include "facecap/geometry/convex_polygon.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace facecap {
namespace {

// Independent definition: a strictly convex polygon has, for every edge, all other vertices
// strictly on one and the same side of the edge's line.
bool AllVerticesOnOneSide(const std::vector<Eigen::Vector2d>& polygon) {
  const size_t n = polygon.size();
  int side = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d edge = polygon[(i + 1) % n] - polygon[i];
    for (size_t j = 0; j < n; ++j) {
      if (j == i || j == (i + 1) % n) continue;
      const Eigen::Vector2d to = polygon[j] - polygon[i];
      const double cross = edge.x() * to.y() - edge.y() * to.x();
      const int this_side = cross > 0 ? 1 : (cross < 0 ? -1 : 0);
      if (this_side == 0) return false;
      if (side == 0) side = this_side;
      if (this_side != side) return false;
    }
  }
  return n >= 3;
}

TEST(ConvexPolygon, KnownShapes) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_TRUE(IsConvexPolygon(square));
  EXPECT_DOUBLE_EQ(TwiceSignedArea(square), 8.0);
  std::vector<Eigen::Vector2d> clockwise(square.rbegin(), square.rend());
  EXPECT_TRUE(IsConvexPolygon(clockwise));
  EXPECT_DOUBLE_EQ(TwiceSignedArea(clockwise), -8.0);
  EXPECT_DOUBLE_EQ(PolygonPerimeter(square), 8.0);
  const std::vector<Eigen::Vector2d> bow_tie = {{0, 0}, {2, 2}, {2, 0}, {0, 2}};
  EXPECT_FALSE(IsConvexPolygon(bow_tie));
  const std::vector<Eigen::Vector2d> dart = {{0, 0}, {2, 1}, {4, 0}, {2, 4}};
  EXPECT_FALSE(IsConvexPolygon(dart));
  const std::vector<Eigen::Vector2d> straight = {{0, 0}, {1, 0}, {2, 0}, {1, 1}};
  EXPECT_FALSE(IsConvexPolygon(straight));
  std::vector<Eigen::Vector2d> pentagram;
  for (int k = 0; k < 5; ++k) {
    pentagram.push_back({std::cos(k * 4 * M_PI / 5), std::sin(k * 4 * M_PI / 5)});
  }
  EXPECT_FALSE(IsConvexPolygon(pentagram));  // Every turn has the same sign: two full turns.
  EXPECT_FALSE(IsConvexPolygon(std::span(square).first(2)));
  const std::vector<Eigen::Vector2d> triangle = {{0, 0}, {3, 0}, {3, 4}};
  EXPECT_DOUBLE_EQ(PolygonPerimeter(triangle), 12.0);
  const std::vector<double> angles = InteriorAngles(triangle);
  EXPECT_NEAR(angles[1], M_PI / 2, 1e-15);
  EXPECT_NEAR(angles[0], std::atan2(4.0, 3.0), 1e-15);
}

TEST(ConvexPolygon, AgreesWithTheEdgeSideTestOnRandomOrders) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> value(-10, 10);
  int convex = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<Eigen::Vector2d> polygon(3 + trial % 5);
    for (Eigen::Vector2d& vertex : polygon) vertex = {value(rng), value(rng)};
    const bool expected = AllVerticesOnOneSide(polygon);
    ASSERT_EQ(IsConvexPolygon(polygon), expected) << "trial " << trial;
    if (!expected) continue;
    ++convex;
    const std::vector<double> angles = InteriorAngles(polygon);
    double sum = 0.0;
    for (double angle : angles) sum += angle;
    EXPECT_NEAR(sum, (polygon.size() - 2) * M_PI, 1e-9);
  }
  EXPECT_GT(convex, 300);
}

TEST(ConvexPolygon, ProjectsOntoTheFaceFramesXyPlane) {
  // A point on the subject's left (x > 0), above eye level, in front of the head centre.
  EXPECT_EQ(ProjectOntoFacePlane(Eigen::Vector3d(30, 12, 80)), Eigen::Vector2d(30, 12));
}

}  // namespace
}  // namespace facecap
