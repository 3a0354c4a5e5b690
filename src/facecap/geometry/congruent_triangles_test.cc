#include "facecap/geometry/congruent_triangles.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "facecap/geometry/horn_alignment.h"
#include "facecap/geometry/rotation.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

Rigid3 RandomRigid(std::mt19937& rng) {
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  return Rigid3::FromRotationVector(Eigen::Vector3d(value(rng), value(rng), value(rng)),
                                    Eigen::Vector3d(50 * value(rng), 50 * value(rng), 600));
}

// Markers on a face are at least about a centimetre apart; so are these points.
std::vector<Eigen::Vector3d> RandomPoints(std::mt19937& rng, int count, double extent,
                                          double min_separation = 10.0) {
  std::uniform_real_distribution<double> value(-extent, extent);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < count) {
    const Eigen::Vector3d point(value(rng), value(rng), 0.4 * value(rng));
    if (std::all_of(points.begin(), points.end(), [&](const Eigen::Vector3d& other) {
          return (other - point).norm() >= min_separation;
        })) {
      points.push_back(point);
    }
  }
  return points;
}

// A scene: current points are the reference points moved by `truth` with noise, some missing,
// in shuffled order, plus distractors. current_to_reference[c] is the truth (-1: distractor).
struct Scene {
  std::vector<Eigen::Vector3d> reference;
  std::vector<Eigen::Vector3d> current;
  std::vector<int> current_to_reference;
  Rigid3 truth;
};

Scene MakeScene(std::mt19937& rng, int reference_count, int missing, int distractors,
                double noise_mm, double extent) {
  Scene scene;
  // Distractors are drawn with the reference points, so that they keep apart from them too.
  std::vector<Eigen::Vector3d> all = RandomPoints(rng, reference_count + distractors, extent);
  scene.reference.assign(all.begin(), all.begin() + reference_count);
  scene.truth = RandomRigid(rng);
  std::normal_distribution<double> noise(0.0, noise_mm);
  std::vector<int> order(reference_count);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  for (int k = missing; k < reference_count; ++k) {
    scene.current.push_back(scene.truth * scene.reference[order[k]] +
                            Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    scene.current_to_reference.push_back(order[k]);
  }
  for (int k = reference_count; k < reference_count + distractors; ++k) {
    scene.current.push_back(scene.truth * all[k]);
    scene.current_to_reference.push_back(-1);
  }
  // Shuffle the current points together with their truth.
  std::vector<int> shuffle(scene.current.size());
  std::iota(shuffle.begin(), shuffle.end(), 0);
  std::shuffle(shuffle.begin(), shuffle.end(), rng);
  Scene shuffled = scene;
  for (size_t k = 0; k < shuffle.size(); ++k) {
    shuffled.current[k] = scene.current[shuffle[k]];
    shuffled.current_to_reference[k] = scene.current_to_reference[shuffle[k]];
  }
  return shuffled;
}

double Area(const std::vector<Eigen::Vector3d>& points, int a, int b, int c) {
  return 0.5 * (points[b] - points[a]).cross(points[c] - points[a]).norm();
}

// Every ordered triple against every ordered triple: the definition, without pruning.
CongruentTriangleMatch BruteForce(const std::vector<Eigen::Vector3d>& reference,
                                  const std::vector<Eigen::Vector3d>& current,
                                  const CongruentTriangleOptions& options) {
  CongruentTriangleMatch best;
  best.rms_residual_mm = std::numeric_limits<double>::infinity();
  const int nr = reference.size(), nc = current.size();
  for (int a = 0; a < nr; ++a) {
    for (int b = a + 1; b < nr; ++b) {
      for (int c = b + 1; c < nr; ++c) {
        const std::array<int, 3> r = {a, b, c};
        for (int x = 0; x < nc; ++x) {
          for (int y = 0; y < nc; ++y) {
            for (int z = 0; z < nc; ++z) {
              if (x == y || y == z || x == z) continue;
              const std::array<int, 3> q = {x, y, z};
              bool ok = true;
              for (int i = 0; i < 3 && ok; ++i) {
                const int j = (i + 1) % 3;
                const double side_r = (reference[r[i]] - reference[r[j]]).norm();
                const double side_c = (current[q[i]] - current[q[j]]).norm();
                ok = side_r >= options.min_side_mm && side_c >= options.min_side_mm &&
                     std::abs(side_r - side_c) <= options.side_tolerance_mm;
              }
              if (!ok) continue;
              const std::vector<Eigen::Vector3d> from = {reference[a], reference[b], reference[c]};
              const std::vector<Eigen::Vector3d> to = {current[x], current[y], current[z]};
              const HornAlignment pose = AlignHorn(from, to);
              if (!pose.ok()) continue;
              int support = 3;
              for (int k = 0; k < nr; ++k) {
                if (k == a || k == b || k == c) continue;
                for (const Eigen::Vector3d& point : current) {
                  if ((point - pose.q_from_p * reference[k]).norm() <= options.support_radius_mm) {
                    ++support;
                    break;
                  }
                }
              }
              if (support < options.min_support) continue;
              const double area = Area(reference, a, b, c);
              if (best.found() &&
                  (area < best.reference_area_mm2 || (area == best.reference_area_mm2 &&
                                                      pose.rms_residual >= best.rms_residual_mm))) {
                continue;
              }
              best.status = CongruentTriangleStatus::kFound;
              best.reference_indices = r;
              best.current_indices = q;
              best.reference_area_mm2 = area;
              best.rms_residual_mm = pose.rms_residual;
              best.current_from_reference = pose.q_from_p;
            }
          }
        }
      }
    }
  }
  return best;
}

TEST(FindLargestCongruentTriangle, FindsTheRightTriangleAmongDistractors) {
  std::mt19937 rng(1);
  CongruentTriangleOptions options;
  options.min_support = 6;  // Rejects chance congruences with the distractors.
  for (int trial = 0; trial < 30; ++trial) {
    const Scene scene = MakeScene(rng, 12, 3, 10, 0.2, 80.0);
    const CongruentTriangleMatch match =
        FindLargestCongruentTriangle(scene.reference, scene.current, options);
    ASSERT_TRUE(match.found()) << match.message;
    for (int v = 0; v < 3; ++v) {
      EXPECT_EQ(scene.current_to_reference[match.current_indices[v]], match.reference_indices[v]);
    }
    EXPECT_LT(RotationAngleBetween(match.current_from_reference.RotationQuaternion(),
                                   scene.truth.RotationQuaternion()),
              0.05);  // Three points with 0.2 mm noise; the tracker refines with all matches.
    EXPECT_GE(match.support, 9);  // The 9 reference points still seen, noise far below 3 mm.
  }
}

TEST(FindLargestCongruentTriangle, PrefersTheLargestPresentTriangle) {
  std::mt19937 rng(2);
  CongruentTriangleOptions options;
  // Without a support test a triangle through a missing point can be congruent, by chance, to
  // a triangle of present points (within 1.5 mm) and be larger: the paper's method as it is.
  options.min_support = 5;
  for (int trial = 0; trial < 30; ++trial) {
    const Scene scene = MakeScene(rng, 10, 3, 0, 0.0, 80.0);
    const CongruentTriangleMatch match =
        FindLargestCongruentTriangle(scene.reference, scene.current, options);
    ASSERT_TRUE(match.found());
    // The largest triangle of the reference points that are still present.
    std::vector<int> present;
    for (int r : scene.current_to_reference) present.push_back(r);
    double largest = 0.0;
    for (int a : present) {
      for (int b : present) {
        for (int c : present) {
          if (a < b && b < c) largest = std::max(largest, Area(scene.reference, a, b, c));
        }
      }
    }
    EXPECT_NEAR(match.reference_area_mm2, largest, 1e-9);
    EXPECT_LT(match.rms_residual_mm, 1e-9);
  }
}

TEST(FindLargestCongruentTriangle, NoneWhenNothingIsCongruent) {
  std::mt19937 rng(3);
  CongruentTriangleOptions options;
  options.min_side_mm = 0.0;
  // Reference sides are at most 35 mm; the current cloud, five times larger, has no side below
  // 50 mm, so no triangle can be congruent.
  std::vector<Eigen::Vector3d> reference;
  for (int k = 0; k < 6; ++k) {
    reference.push_back(Eigen::Vector3d(10 * std::cos(k), 10 * std::sin(k), k));
  }
  std::vector<Eigen::Vector3d> current;
  for (const Eigen::Vector3d& point : reference) current.push_back(5.0 * point);
  const CongruentTriangleMatch match = FindLargestCongruentTriangle(reference, current, options);
  EXPECT_EQ(match.status, CongruentTriangleStatus::kNotFound);
  EXPECT_FALSE(BruteForce(reference, current, options).found());

  EXPECT_EQ(FindLargestCongruentTriangle(reference, std::span(current).first(2)).status,
            CongruentTriangleStatus::kTooFewPoints);
  options.max_current_points = 5;
  EXPECT_EQ(FindLargestCongruentTriangle(reference, current, options).status,
            CongruentTriangleStatus::kTooManyPoints);
  options.side_tolerance_mm = 0.0;
  EXPECT_THROW(options.Check(), Error);
}

TEST(FindLargestCongruentTriangle, MatchesBruteForceOnSmallRandomCases) {
  std::mt19937 rng(4);
  int found = 0;
  for (int trial = 0; trial < 120; ++trial) {
    CongruentTriangleOptions options;
    options.side_tolerance_mm = 3.0;  // Loose, so that chance congruences occur.
    options.min_side_mm = 5.0;
    options.min_support = 3 + trial % 3;
    const Scene scene = MakeScene(rng, 4 + trial % 3, trial % 3, trial % 4, 0.8, 40.0);
    const CongruentTriangleMatch fast =
        FindLargestCongruentTriangle(scene.reference, scene.current, options);
    const CongruentTriangleMatch slow = BruteForce(scene.reference, scene.current, options);
    ASSERT_EQ(fast.found(), slow.found()) << "trial " << trial;
    if (!fast.found()) continue;
    ++found;
    EXPECT_NEAR(fast.reference_area_mm2, slow.reference_area_mm2, 1e-9) << "trial " << trial;
    EXPECT_NEAR(fast.rms_residual_mm, slow.rms_residual_mm, 1e-9) << "trial " << trial;
    EXPECT_EQ(fast.reference_indices, slow.reference_indices) << "trial " << trial;
    EXPECT_EQ(fast.current_indices, slow.current_indices) << "trial " << trial;
  }
  EXPECT_GT(found, 60);
}

}  // namespace
}  // namespace facecap
