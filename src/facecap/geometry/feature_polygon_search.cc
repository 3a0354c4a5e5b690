#include "facecap/geometry/feature_polygon_search.h"

#include <cmath>
#include <string>

#include "facecap/geometry/convex_polygon.h"
#include "facecap/util/error.h"

namespace facecap {

std::optional<EyeLids> FindEyeLids(const Eigen::Vector2d& canthus_a,
                                   const Eigen::Vector2d& canthus_b,
                                   std::span<const Eigen::Vector2d> candidates) {
  // The normal of the canthus line that points up (+y) tells above from below.
  const Eigen::Vector2d along = canthus_b - canthus_a;
  Eigen::Vector2d up(-along.y(), along.x());
  if (up.y() < 0) up = -up;
  std::optional<EyeLids> best;
  const int count = static_cast<int>(candidates.size());
  for (int upper = 0; upper < count; ++upper) {
    if (!(up.dot(candidates[upper] - canthus_a) > 0)) continue;
    for (int lower = 0; lower < count; ++lower) {
      if (!(up.dot(candidates[lower] - canthus_a) < 0)) continue;
      const std::array<Eigen::Vector2d, 4> quadrangle = {canthus_a, candidates[upper], canthus_b,
                                                         candidates[lower]};
      if (!IsConvexPolygon(quadrangle)) continue;
      const double perimeter = PolygonPerimeter(quadrangle);
      if (!best || perimeter < best->perimeter) best = EyeLids{upper, lower, perimeter};
    }
  }
  return best;
}

void MouthSearchOptions::Check() const {
  if (!(min_non_corner_angle_rad >= 0.0 && min_non_corner_angle_rad < M_PI)) {
    throw BadInput("MouthSearchOptions: field 'min_non_corner_angle_rad'", "must be in [0, pi)");
  }
  if (max_candidates < 0) {
    throw BadInput("MouthSearchOptions: field 'max_candidates'", "must be >= 0");
  }
}

namespace {

struct MouthSearch {
  const MouthSearchOptions& options;
  std::span<const Eigen::Vector2d> candidates;
  std::array<Eigen::Vector2d, 6> hexagon;
  std::array<int, 6> assignment;
  std::array<bool, 6> missing;
  std::vector<bool> used;
  std::optional<MouthHexagon> best;

  bool Qualifies() const {
    if (!IsConvexPolygon(hexagon)) return false;
    const double area = TwiceSignedArea(hexagon);
    if (options.orientation == PolygonOrientation::kCounterClockwise && area < 0) return false;
    if (options.orientation == PolygonOrientation::kClockwise && area > 0) return false;
    const std::vector<double> angles = InteriorAngles(hexagon);
    for (int v = 0; v < 6; ++v) {
      if (!kMouthVertexIsCorner[v] && !(angles[v] > options.min_non_corner_angle_rad)) {
        return false;
      }
    }
    return true;
  }

  // Depth-first over the injective assignments of candidates to the missing vertices.
  void Search(int vertex) {
    if (vertex == 6) {
      if (!Qualifies()) return;
      const double perimeter = PolygonPerimeter(hexagon);
      if (best && std::abs(perimeter - best->perimeter) <= 1e-9 * perimeter) {
        best->ambiguous = true;
      } else if (!best || perimeter > best->perimeter) {
        best = MouthHexagon{assignment, perimeter, false};
      }
      return;
    }
    if (!missing[vertex]) return Search(vertex + 1);
    for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
      if (used[c]) continue;
      used[c] = true;
      assignment[vertex] = c;
      hexagon[vertex] = candidates[c];
      Search(vertex + 1);
      used[c] = false;
    }
    assignment[vertex] = -1;
  }
};

}  // namespace

std::optional<MouthHexagon> FindMouthHexagon(
    const std::array<std::optional<Eigen::Vector2d>, 6>& found_vertices,
    std::span<const Eigen::Vector2d> candidates, const MouthSearchOptions& options) {
  options.Check();
  if (static_cast<int>(candidates.size()) > options.max_candidates) return std::nullopt;
  MouthSearch search{options, candidates, {}, {-1, -1, -1, -1, -1, -1}, {}, {}, std::nullopt};
  search.used.assign(candidates.size(), false);
  for (int v = 0; v < 6; ++v) {
    search.missing[v] = !found_vertices[v].has_value();
    if (found_vertices[v]) search.hexagon[v] = *found_vertices[v];
  }
  search.Search(0);
  return search.best;
}

}  // namespace facecap
