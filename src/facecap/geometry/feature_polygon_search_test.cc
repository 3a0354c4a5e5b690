#include "facecap/geometry/feature_polygon_search.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "facecap/geometry/convex_polygon.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// An eye seen from the front (mm): canthi 30 mm apart, lids 5 mm above and below.
const Eigen::Vector2d kCanthusA(-15, 0), kCanthusB(15, 0);
const Eigen::Vector2d kUpperLid(1, 5), kLowerLid(-1, -4);

TEST(FindEyeLids, PicksTheLidsAmongShuffledDistractors) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    // An eyebrow marker above, a cheek marker below, a nose marker beside: all farther out.
    std::vector<Eigen::Vector2d> candidates = {kUpperLid, kLowerLid, {0, 22}, {-4, -25}, {30, -5}};
    std::vector<int> order(candidates.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<Eigen::Vector2d> shuffled;
    for (int k : order) shuffled.push_back(candidates[k]);
    const std::optional<EyeLids> lids = FindEyeLids(kCanthusA, kCanthusB, shuffled);
    ASSERT_TRUE(lids.has_value());
    EXPECT_EQ(order[lids->upper], 0);
    EXPECT_EQ(order[lids->lower], 1);
    const std::vector<Eigen::Vector2d> quadrangle = {kCanthusA, kUpperLid, kCanthusB, kLowerLid};
    EXPECT_DOUBLE_EQ(lids->perimeter, PolygonPerimeter(quadrangle));
  }
}

TEST(FindEyeLids, MatchesBruteForceOnRandomCandidates) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> x(-25, 25), y(-15, 15);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Eigen::Vector2d> candidates(2 + trial % 6);
    for (Eigen::Vector2d& c : candidates) c = {x(rng), y(rng)};
    // The canthus line is horizontal here, so above is simply y > 0.
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& upper : candidates) {
      for (const Eigen::Vector2d& lower : candidates) {
        if (!(upper.y() > 0 && lower.y() < 0)) continue;
        // A quadrangle is convex iff its diagonals cross inside both.
        const Eigen::Vector2d d1 = kCanthusB - kCanthusA, d2 = lower - upper;
        const Eigen::Matrix2d m = (Eigen::Matrix2d() << d1, -d2).finished();
        const Eigen::Vector2d st = m.inverse() * (upper - kCanthusA);
        if (!(st(0) > 0 && st(0) < 1 && st(1) > 0 && st(1) < 1)) continue;
        best = std::min(best, (upper - kCanthusA).norm() + (kCanthusB - upper).norm() +
                                  (lower - kCanthusB).norm() + (kCanthusA - lower).norm());
      }
    }
    const std::optional<EyeLids> lids = FindEyeLids(kCanthusA, kCanthusB, candidates);
    ASSERT_EQ(lids.has_value(), std::isfinite(best)) << "trial " << trial;
    if (lids) {
      EXPECT_NEAR(lids->perimeter, best, 1e-9);
    }
  }
}

// A mouth seen from the front (mm), in the paper's order: A, B on the upper lip, C the corner
// on the subject's left (+x), D, E on the lower lip, F the other corner. Clockwise.
const std::array<Eigen::Vector2d, 6> kMouth = {Eigen::Vector2d(-10, 8),   Eigen::Vector2d(10, 8),
                                               Eigen::Vector2d(25, 0),    Eigen::Vector2d(10, -10),
                                               Eigen::Vector2d(-10, -10), Eigen::Vector2d(-25, 0)};

// Independent reference: every ordered choice of candidates for the missing vertices through
// std::next_permutation over all candidate orders, convexity by the edge-side test, angles by
// acos.
std::optional<double> BruteForceMouth(const std::array<std::optional<Eigen::Vector2d>, 6>& found,
                                      const std::vector<Eigen::Vector2d>& candidates,
                                      PolygonOrientation orientation) {
  std::vector<int> missing;
  for (int v = 0; v < 6; ++v) {
    if (!found[v]) missing.push_back(v);
  }
  std::vector<int> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  std::optional<double> best;
  do {
    if (order.size() < missing.size()) break;
    std::array<Eigen::Vector2d, 6> hexagon;
    for (int v = 0; v < 6; ++v) {
      if (found[v]) hexagon[v] = *found[v];
    }
    for (size_t k = 0; k < missing.size(); ++k) hexagon[missing[k]] = candidates[order[k]];
    int side = 0;
    bool convex = true;
    for (int i = 0; i < 6 && convex; ++i) {
      const Eigen::Vector2d edge = hexagon[(i + 1) % 6] - hexagon[i];
      for (int j = 0; j < 6 && convex; ++j) {
        if (j == i || j == (i + 1) % 6) continue;
        const Eigen::Vector2d to = hexagon[j] - hexagon[i];
        const int s = edge.x() * to.y() - edge.y() * to.x() > 0 ? 1 : -1;
        if (side == 0) side = s;
        convex = s == side;
      }
    }
    if (!convex) continue;
    if (orientation == PolygonOrientation::kClockwise && side > 0) continue;
    if (orientation == PolygonOrientation::kCounterClockwise && side < 0) continue;
    bool angles_ok = true;
    for (int v : {0, 1, 3, 4}) {
      const Eigen::Vector2d a = hexagon[(v + 5) % 6] - hexagon[v];
      const Eigen::Vector2d b = hexagon[(v + 1) % 6] - hexagon[v];
      angles_ok = angles_ok && std::acos(a.dot(b) / (a.norm() * b.norm())) > M_PI / 2;
    }
    if (!angles_ok) continue;
    double perimeter = 0;
    for (int i = 0; i < 6; ++i) perimeter += (hexagon[(i + 1) % 6] - hexagon[i]).norm();
    if (!best || perimeter > *best) best = perimeter;
  } while (std::next_permutation(order.begin(), order.end()));
  return best;
}

TEST(FindMouthHexagon, RecoversMissingVerticesAmongShuffledDistractors) {
  std::mt19937 rng(3);
  MouthSearchOptions options;
  options.orientation = PolygonOrientation::kClockwise;
  for (int trial = 0; trial < 40; ++trial) {
    // Two to four vertices lost; the candidates are they, in shuffled order, plus detections
    // inside the mouth (teeth) and a nose marker above (whose hexagon breaks the angle test).
    std::array<std::optional<Eigen::Vector2d>, 6> found;
    std::vector<int> lost_order = {0, 1, 2, 3, 4, 5};
    std::shuffle(lost_order.begin(), lost_order.end(), rng);
    const int lost = 2 + trial % 3;
    std::vector<Eigen::Vector2d> candidates = {{0, 2}, {4, -3}, {0, 28}};
    std::vector<int> truth_of_candidate = {-1, -1, -1};
    for (int v = 0; v < 6; ++v) found[v] = kMouth[v];
    for (int k = 0; k < lost; ++k) {
      found[lost_order[k]].reset();
      candidates.push_back(kMouth[lost_order[k]]);
      truth_of_candidate.push_back(lost_order[k]);
    }
    std::vector<int> shuffle(candidates.size());
    std::iota(shuffle.begin(), shuffle.end(), 0);
    std::shuffle(shuffle.begin(), shuffle.end(), rng);
    std::vector<Eigen::Vector2d> shuffled;
    std::vector<int> shuffled_truth;
    for (int k : shuffle) {
      shuffled.push_back(candidates[k]);
      shuffled_truth.push_back(truth_of_candidate[k]);
    }
    const std::optional<MouthHexagon> mouth = FindMouthHexagon(found, shuffled, options);
    ASSERT_TRUE(mouth.has_value()) << "trial " << trial;
    EXPECT_FALSE(mouth->ambiguous);
    for (int v = 0; v < 6; ++v) {
      if (found[v]) {
        EXPECT_EQ(mouth->candidate_for_vertex[v], -1);
      } else {
        ASSERT_GE(mouth->candidate_for_vertex[v], 0);
        EXPECT_EQ(shuffled_truth[mouth->candidate_for_vertex[v]], v) << "trial " << trial;
      }
    }
    EXPECT_NEAR(mouth->perimeter, PolygonPerimeter(kMouth), 1e-9);
    const std::optional<double> reference =
        BruteForceMouth(found, shuffled, PolygonOrientation::kClockwise);
    ASSERT_TRUE(reference.has_value());
    EXPECT_NEAR(mouth->perimeter, *reference, 1e-9);
  }
}

TEST(FindMouthHexagon, MatchesBruteForceOnRandomCandidates) {
  std::mt19937 rng(4);
  std::normal_distribution<double> jitter(0.0, 4.0);
  for (int trial = 0; trial < 150; ++trial) {
    std::array<std::optional<Eigen::Vector2d>, 6> found;
    std::vector<Eigen::Vector2d> candidates;
    for (int v = 0; v < 6; ++v) {
      const Eigen::Vector2d point = kMouth[v] + Eigen::Vector2d(jitter(rng), jitter(rng));
      if ((v + trial) % 3 == 0) {
        candidates.push_back(point);
      } else {
        found[v] = point;
      }
    }
    for (int extra = 0; extra < trial % 3; ++extra) {
      candidates.push_back({15 * jitter(rng) / 4, 10 * jitter(rng) / 4});
    }
    const PolygonOrientation orientation =
        trial % 2 ? PolygonOrientation::kAny : PolygonOrientation::kClockwise;
    MouthSearchOptions options;
    options.orientation = orientation;
    const std::optional<MouthHexagon> mouth = FindMouthHexagon(found, candidates, options);
    const std::optional<double> reference = BruteForceMouth(found, candidates, orientation);
    ASSERT_EQ(mouth.has_value(), reference.has_value()) << "trial " << trial;
    if (mouth) {
      EXPECT_NEAR(mouth->perimeter, *reference, 1e-9) << "trial " << trial;
    }
  }
}

TEST(FindMouthHexagon, ReportsTheHalfTurnAmbiguityAndBounds) {
  // Nothing found: labelling A..F and its half turn D, E, F, A, B, C have the same hexagon.
  const std::array<std::optional<Eigen::Vector2d>, 6> none;
  const std::vector<Eigen::Vector2d> all(kMouth.begin(), kMouth.end());
  MouthSearchOptions options;
  options.orientation = PolygonOrientation::kClockwise;
  const std::optional<MouthHexagon> mouth = FindMouthHexagon(none, all, options);
  ASSERT_TRUE(mouth.has_value());
  EXPECT_TRUE(mouth->ambiguous);
  EXPECT_NEAR(mouth->perimeter, PolygonPerimeter(kMouth), 1e-9);
  // The wrong orientation admits none.
  options.orientation = PolygonOrientation::kCounterClockwise;
  std::array<std::optional<Eigen::Vector2d>, 6> five;
  for (int v = 1; v < 6; ++v) five[v] = kMouth[v];
  EXPECT_FALSE(FindMouthHexagon(five, std::vector<Eigen::Vector2d>{kMouth[0]}, options));
  options.max_candidates = 3;
  EXPECT_FALSE(FindMouthHexagon(none, all, options));
  options.min_non_corner_angle_rad = -1;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace facecap
