#include "facecap/geometry/convex_polygon.h"

#include <cmath>

namespace facecap {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

double TwiceSignedArea(std::span<const Eigen::Vector2d> vertices) {
  double area = 0.0;
  for (size_t i = 0; i < vertices.size(); ++i) {
    area += Cross(vertices[i], vertices[(i + 1) % vertices.size()]);
  }
  return area;
}

double PolygonPerimeter(std::span<const Eigen::Vector2d> vertices) {
  double perimeter = 0.0;
  for (size_t i = 0; i < vertices.size(); ++i) {
    perimeter += (vertices[(i + 1) % vertices.size()] - vertices[i]).norm();
  }
  return perimeter;
}

bool IsConvexPolygon(std::span<const Eigen::Vector2d> vertices) {
  const size_t n = vertices.size();
  if (n < 3) return false;
  double sign = 0.0;
  double total_turn = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d incoming = vertices[i] - vertices[(i + n - 1) % n];
    const Eigen::Vector2d outgoing = vertices[(i + 1) % n] - vertices[i];
    const double turn = Cross(incoming, outgoing);
    if (!(turn != 0.0)) return false;  // Collinear, repeated or non-finite vertices.
    if (sign == 0.0) sign = turn > 0 ? 1.0 : -1.0;
    if (turn * sign < 0.0) return false;
    total_turn += std::atan2(turn, incoming.dot(outgoing));
  }
  return std::abs(std::abs(total_turn) - 2.0 * M_PI) < 1e-6;
}

std::vector<double> InteriorAngles(std::span<const Eigen::Vector2d> vertices) {
  const size_t n = vertices.size();
  std::vector<double> angles(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d to_previous = vertices[(i + n - 1) % n] - vertices[i];
    const Eigen::Vector2d to_next = vertices[(i + 1) % n] - vertices[i];
    // atan2 of |cross| and dot keeps precision at angles near 0 and pi, unlike acos.
    angles[i] = std::atan2(std::abs(Cross(to_previous, to_next)), to_previous.dot(to_next));
  }
  return angles;
}

}  // namespace facecap
