#include "facecap/geometry/congruent_triangles.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "facecap/geometry/horn_alignment.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// Distances between all pairs of n points, row-major: distances[i * n + j] = |p_i - p_j|.
std::vector<double> PairwiseDistances(std::span<const Eigen::Vector3d> points) {
  const size_t n = points.size();
  std::vector<double> distances(n * n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      distances[i * n + j] = distances[j * n + i] = (points[i] - points[j]).norm();
    }
  }
  return distances;
}

// A reference triangle a < b < c waiting in the queue by area: the vertices packed 21 bits
// each, a first, so that among equal areas the packed value orders the triangles as they were
// enumerated.
struct QueuedTriangle {
  double area;
  std::uint64_t vertices;
};
constexpr int kVertexBits = 21;
constexpr std::uint64_t kVertexMask = (std::uint64_t{1} << kVertexBits) - 1;

// Queue order: larger area first, then the earlier triangle.
bool QueuedAfter(const QueuedTriangle& x, const QueuedTriangle& y) {
  return x.area < y.area || (x.area == y.area && x.vertices > y.vertices);
}

// A current point's neighbour and its distance.
struct Neighbour {
  double distance;
  int point;
};

// 3 + the reference points outside the triangle that `current_from_reference` maps within
// `radius` of some current point; counting stops, short of the full count, once the points left
// cannot lift it to `needed` (a search for a large support rejects most poses after a few points).
int CountSupport(std::span<const Eigen::Vector3d> reference_points,
                 std::span<const Eigen::Vector3d> current_points,
                 const std::array<int, 3>& triangle, const Rigid3& current_from_reference,
                 double radius, int needed) {
  int support = 3;
  int left = static_cast<int>(reference_points.size()) - 3;  // Not yet examined.
  const double radius_squared = radius * radius;
  for (int r = 0; r < static_cast<int>(reference_points.size()); ++r) {
    if (r == triangle[0] || r == triangle[1] || r == triangle[2]) continue;
    if (support + left < needed) break;
    --left;
    const Eigen::Vector3d mapped = current_from_reference * reference_points[r];
    for (const Eigen::Vector3d& current : current_points) {
      if ((current - mapped).squaredNorm() <= radius_squared) {
        ++support;
        break;
      }
    }
  }
  return support;
}

}  // namespace

void CongruentTriangleOptions::Check() const {
  const std::string where = "CongruentTriangleOptions: field ";
  if (!(side_tolerance_mm > 0.0)) {
    throw BadInput(where + "'side_tolerance_mm'", "must be > 0");
  }
  if (!(min_side_mm >= 0.0)) throw BadInput(where + "'min_side_mm'", "must be >= 0");
  if (!(support_radius_mm > 0.0)) throw BadInput(where + "'support_radius_mm'", "must be > 0");
  if (max_reference_points < 3 || max_current_points < 3) {
    throw BadInput(where + "'max_reference_points' / 'max_current_points'", "must be >= 3");
  }
}

CongruentTriangleMatch FindLargestCongruentTriangle(
    std::span<const Eigen::Vector3d> reference_points,
    std::span<const Eigen::Vector3d> current_points, const CongruentTriangleOptions& options) {
  options.Check();
  CongruentTriangleMatch best;
  const int reference_count = static_cast<int>(reference_points.size());
  const int current_count = static_cast<int>(current_points.size());
  if (reference_count < 3 || current_count < 3) {
    best.status = CongruentTriangleStatus::kTooFewPoints;
    best.message = "a triangle needs 3 points on each side";
    return best;
  }
  if (reference_count > options.max_reference_points ||
      current_count > options.max_current_points) {
    best.status = CongruentTriangleStatus::kTooManyPoints;
    best.message = std::to_string(reference_count) + " reference and " +
                   std::to_string(current_count) + " current points exceed the search bounds (" +
                   std::to_string(options.max_reference_points) + ", " +
                   std::to_string(options.max_current_points) + ")";
    return best;
  }

  // The reference triangles by decreasing area, popped from a heap: the search stops at the
  // first that matches, which on a face lies among the first few dozen of thousands, so the
  // rest are never sorted.
  const double min_side = options.min_side_mm;
  const std::vector<double> reference_distances = PairwiseDistances(reference_points);
  const auto reference_distance = [&](int i, int j) {
    return reference_distances[static_cast<size_t>(i) * reference_count + j];
  };
  std::vector<QueuedTriangle> queue;
  queue.reserve(static_cast<size_t>(reference_count) * (reference_count - 1) *
                (reference_count - 2) / 6);
  for (int a = 0; a < reference_count; ++a) {
    for (int b = a + 1; b < reference_count; ++b) {
      if (reference_distance(a, b) < min_side) continue;
      for (int c = b + 1; c < reference_count; ++c) {
        if (reference_distance(b, c) < min_side || reference_distance(a, c) < min_side) continue;
        const double area = 0.5 * (reference_points[b] - reference_points[a])
                                      .cross(reference_points[c] - reference_points[a])
                                      .norm();
        queue.push_back({area, static_cast<std::uint64_t>(a) << (2 * kVertexBits) |
                                   static_cast<std::uint64_t>(b) << kVertexBits |
                                   static_cast<std::uint64_t>(c)});
      }
    }
  }
  std::make_heap(queue.begin(), queue.end(), QueuedAfter);

  // Each current point's neighbours at distances long enough for a side, by distance: the
  // current triangles congruent to a reference triangle are found from each point x0, its
  // neighbours x1 at the length of the side from vertex 0 to vertex 1, and its neighbours x2 at
  // the length of the side from vertex 0 to vertex 2.
  const std::vector<double> current_distances = PairwiseDistances(current_points);
  const auto current_distance = [&](int i, int j) {
    return current_distances[static_cast<size_t>(i) * current_count + j];
  };
  std::vector<std::vector<Neighbour>> neighbours(current_count);
  for (int i = 0; i < current_count; ++i) {
    for (int j = 0; j < current_count; ++j) {
      if (j != i && current_distance(i, j) >= min_side)
        neighbours[i].push_back({current_distance(i, j), j});
    }
    std::sort(neighbours[i].begin(), neighbours[i].end(),
              [](const Neighbour& x, const Neighbour& y) {
                return x.distance < y.distance || (x.distance == y.distance && x.point < y.point);
              });
  }
  const double tolerance = options.side_tolerance_mm;
  // A current side matches a reference side within the tolerance.
  const auto fits = [tolerance](double reference_length, double current_length) {
    return std::abs(reference_length - current_length) <= tolerance;
  };
  // The neighbours of x0 whose distance lies within the tolerance of `length`: looked up in a
  // range wider by more than the rounding of its ends, then tested as |length - distance| <=
  // tolerance, as the sides of the triangles are.
  const double reach = tolerance + 1e-9;
  const auto at_length = [&](int x0, double length) {
    const std::vector<Neighbour>& sorted = neighbours[x0];
    const auto first = std::lower_bound(
        sorted.begin(), sorted.end(), length - reach,
        [](const Neighbour& neighbour, double bound) { return neighbour.distance < bound; });
    const auto last = std::upper_bound(
        first, sorted.end(), length + reach,
        [](double bound, const Neighbour& neighbour) { return bound < neighbour.distance; });
    return std::span<const Neighbour>(first, last);
  };

  best.rms_residual_mm = std::numeric_limits<double>::infinity();
  bool found = false;
  while (!queue.empty()) {
    std::pop_heap(queue.begin(), queue.end(), QueuedAfter);
    const QueuedTriangle reference = queue.back();
    queue.pop_back();
    // Triangles of equal area are all examined, so that ties go to the smaller residual.
    if (found && reference.area < best.reference_area_mm2) break;
    const std::array<int, 3> vertices = {
        static_cast<int>(reference.vertices >> (2 * kVertexBits)),
        static_cast<int>(reference.vertices >> kVertexBits & kVertexMask),
        static_cast<int>(reference.vertices & kVertexMask)};
    // sides[e]: the side opposite vertex e, which current vertices x[(e + 1) % 3] and
    // x[(e + 2) % 3] must span within the tolerance.
    std::array<double, 3> sides;
    for (int e = 0; e < 3; ++e) {
      sides[e] = reference_distance(vertices[(e + 1) % 3], vertices[(e + 2) % 3]);
    }
    for (int x0 = 0; x0 < current_count; ++x0) {
      std::optional<std::span<const Neighbour>> thirds;  // Looked up for the first x1 only.
      for (const Neighbour& second : at_length(x0, sides[2])) {
        if (!fits(sides[2], second.distance)) continue;
        const int x1 = second.point;
        if (!thirds) thirds = at_length(x0, sides[1]);
        for (const Neighbour& third : *thirds) {
          const int x2 = third.point;
          if (x2 == x1 || !fits(sides[1], third.distance)) continue;
          const double to_x1 = current_distance(x1, x2);
          if (!(fits(sides[0], to_x1) && to_x1 >= min_side)) continue;
          const std::array<int, 3> current_indices = {x0, x1, x2};
          std::array<Eigen::Vector3d, 3> from, to;
          for (int v = 0; v < 3; ++v) {
            from[v] = reference_points[vertices[v]];
            to[v] = current_points[current_indices[v]];
          }
          const HornAlignment pose = AlignHorn(from, to);
          if (!pose.ok()) continue;
          if (found && !(pose.rms_residual < best.rms_residual_mm)) continue;
          const int support =
              options.min_support > 3
                  ? CountSupport(reference_points, current_points, vertices, pose.q_from_p,
                                 options.support_radius_mm, options.min_support)
                  : 3;
          if (support < options.min_support) continue;
          found = true;
          best.reference_indices = vertices;
          best.current_indices = current_indices;
          best.reference_area_mm2 = reference.area;
          best.current_from_reference = pose.q_from_p;
          best.rms_residual_mm = pose.rms_residual;
        }
      }
    }
  }
  if (!found) {
    best = CongruentTriangleMatch();
    best.status = CongruentTriangleStatus::kNotFound;
    best.message = "no congruent triangle pair";
    return best;
  }
  best.status = CongruentTriangleStatus::kFound;
  best.support = CountSupport(reference_points, current_points, best.reference_indices,
                              best.current_from_reference, options.support_radius_mm,
                              /*needed=*/0);
  return best;
}

}  // namespace facecap
