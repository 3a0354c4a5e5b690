#include "facecap/geometry/congruent_triangles.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "facecap/geometry/horn_alignment.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

struct Triangle {
  std::array<int, 3> vertices;  // Point indices.
  // sides[e] = |vertex (e+1)%3 - vertex (e+2)%3|, the side opposite vertex e.
  std::array<double, 3> sides;
  std::array<double, 3> sorted_sides;
  double area;
};

Triangle MakeTriangle(std::span<const Eigen::Vector3d> points, int a, int b, int c) {
  Triangle triangle;
  triangle.vertices = {a, b, c};
  for (int e = 0; e < 3; ++e) {
    triangle.sides[e] =
        (points[triangle.vertices[(e + 1) % 3]] - points[triangle.vertices[(e + 2) % 3]]).norm();
  }
  triangle.sorted_sides = triangle.sides;
  std::sort(triangle.sorted_sides.begin(), triangle.sorted_sides.end());
  triangle.area = 0.5 * (points[b] - points[a]).cross(points[c] - points[a]).norm();
  return triangle;
}

bool LongEnough(const Triangle& triangle, double min_side_mm) {
  return triangle.sorted_sides[0] >= min_side_mm;
}

// A key that sorts triangles by their quantised sorted sides, longest first, so that the
// triangles whose sides lie in a given box of cells form a few contiguous runs.
using Key = std::uint64_t;
constexpr int kCellBits = 21;

Key MakeKey(std::int64_t longest, std::int64_t middle, std::int64_t shortest) {
  return (static_cast<Key>(longest) << (2 * kCellBits)) | (static_cast<Key>(middle) << kCellBits) |
         static_cast<Key>(shortest);
}

std::int64_t Cell(double length, double cell_size) {
  return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(length / cell_size)), 0,
                                  (std::int64_t{1} << kCellBits) - 1);
}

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

constexpr std::array<std::array<int, 3>, 6> kPermutations = {
    {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};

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

  const double cell_size = options.side_tolerance_mm;
  std::vector<std::pair<Key, Triangle>> current_triangles;
  for (int a = 0; a < current_count; ++a) {
    for (int b = a + 1; b < current_count; ++b) {
      for (int c = b + 1; c < current_count; ++c) {
        const Triangle triangle = MakeTriangle(current_points, a, b, c);
        if (!LongEnough(triangle, options.min_side_mm)) continue;
        const auto& s = triangle.sorted_sides;
        current_triangles.emplace_back(
            MakeKey(Cell(s[2], cell_size), Cell(s[1], cell_size), Cell(s[0], cell_size)), triangle);
      }
    }
  }
  std::sort(current_triangles.begin(), current_triangles.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });

  std::vector<Triangle> reference_triangles;
  for (int a = 0; a < reference_count; ++a) {
    for (int b = a + 1; b < reference_count; ++b) {
      for (int c = b + 1; c < reference_count; ++c) {
        const Triangle triangle = MakeTriangle(reference_points, a, b, c);
        if (LongEnough(triangle, options.min_side_mm)) reference_triangles.push_back(triangle);
      }
    }
  }
  std::stable_sort(reference_triangles.begin(), reference_triangles.end(),
                   [](const Triangle& x, const Triangle& y) { return x.area > y.area; });

  const double tolerance = options.side_tolerance_mm;
  best.rms_residual_mm = std::numeric_limits<double>::infinity();
  bool found = false;
  for (const Triangle& reference : reference_triangles) {
    // Triangles of equal area are all examined, so that ties go to the smaller residual.
    if (found && reference.area < best.reference_area_mm2) break;
    const auto& r = reference.sorted_sides;
    // Sorted sides within the tolerance is equivalent to some vertex correspondence with
    // every side within it (sorting minimises the largest difference).
    const auto cell_range = [&](double length) {
      return std::pair{Cell(length - tolerance, cell_size), Cell(length + tolerance, cell_size)};
    };
    const auto [longest_lo, longest_hi] = cell_range(r[2]);
    const auto [middle_lo, middle_hi] = cell_range(r[1]);
    const auto [shortest_lo, shortest_hi] = cell_range(r[0]);
    for (std::int64_t longest = longest_lo; longest <= longest_hi; ++longest) {
      for (std::int64_t middle = middle_lo; middle <= middle_hi; ++middle) {
        const auto begin =
            std::lower_bound(current_triangles.begin(), current_triangles.end(),
                             MakeKey(longest, middle, shortest_lo),
                             [](const auto& entry, Key key) { return entry.first < key; });
        const auto end =
            std::upper_bound(begin, current_triangles.end(), MakeKey(longest, middle, shortest_hi),
                             [](Key key, const auto& entry) { return key < entry.first; });
        for (auto it = begin; it != end; ++it) {
          const Triangle& current = it->second;
          for (const std::array<int, 3>& permutation : kPermutations) {
            // Reference vertex v corresponds to current vertex permutation[v]; so does the
            // side opposite each.
            bool congruent = true;
            for (int e = 0; e < 3 && congruent; ++e) {
              congruent = std::abs(reference.sides[e] - current.sides[permutation[e]]) <= tolerance;
            }
            if (!congruent) continue;
            std::array<Eigen::Vector3d, 3> from, to;
            std::array<int, 3> current_indices;
            for (int v = 0; v < 3; ++v) {
              from[v] = reference_points[reference.vertices[v]];
              current_indices[v] = current.vertices[permutation[v]];
              to[v] = current_points[current_indices[v]];
            }
            const HornAlignment pose = AlignHorn(from, to);
            if (!pose.ok()) continue;
            if (found && !(pose.rms_residual < best.rms_residual_mm)) continue;
            const int support =
                options.min_support > 3
                    ? CountSupport(reference_points, current_points, reference.vertices,
                                   pose.q_from_p, options.support_radius_mm, options.min_support)
                    : 3;
            if (support < options.min_support) continue;
            found = true;
            best.reference_indices = reference.vertices;
            best.current_indices = current_indices;
            best.reference_area_mm2 = reference.area;
            best.current_from_reference = pose.q_from_p;
            best.rms_residual_mm = pose.rms_residual;
          }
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
