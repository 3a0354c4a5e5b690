#include "facecap/track/feature_order.h"

#include <gtest/gtest.h>

#include <vector>

#include "facecap/util/error.h"

namespace facecap {
namespace {

using Points = std::vector<Eigen::Vector2d>;

// The left eye of the default layout in the face plane (x toward the subject's left, y up): the
// inner and outer canthi, and the lower lid 6-7 mm below them.
const Points kNeutralEye = {{16, 0}, {48, 1}, {32, -6}};
const std::vector<int> kSides = {1, 1, -1};

TEST(FeatureOrder, KeepsTheLowerLidBelowTheCanthi) {
  EXPECT_TRUE(KeepsOrderUpAndDown(kNeutralEye, kNeutralEye, kSides, 0.25));
  // A squint raises the lower lid half way; the head's pose is removed in the face plane.
  EXPECT_TRUE(KeepsOrderUpAndDown(Points{{16, 0}, {48, 1}, {32, -3}}, kNeutralEye, kSides, 0.25));
  // Stress seed 1, frame 93: the lower lid on the outer canthus's point, the canthus unlabelled.
  const Points neutral = {kNeutralEye[0], kNeutralEye[2]};
  const std::vector<int> sides = {1, -1};
  EXPECT_FALSE(KeepsOrderUpAndDown(Points{{16, 0}, {47.9, 1.1}}, neutral, sides, 0.25));
  // Above the canthi, or only just below them.
  EXPECT_FALSE(KeepsOrderUpAndDown(Points{{16, 0}, {48, 1}, {32, 2}}, kNeutralEye, kSides, 0.25));
  EXPECT_FALSE(KeepsOrderUpAndDown(Points{{16, 0}, {48, 1}, {32, -1}}, kNeutralEye, kSides, 0.25));
  // With no share asked (the tracker's lids), just below is kept, above is not.
  EXPECT_TRUE(KeepsOrderUpAndDown(Points{{16, 0}, {48, 1}, {32, -1.1}}, kNeutralEye, kSides, 0.0));
  EXPECT_FALSE(KeepsOrderUpAndDown(Points{{16, 0}, {47.9, 1.1}}, neutral, sides, 0.0));
}

TEST(FeatureOrder, ComparesOnlyMarkersOfOppositeParts) {
  // The two canthi (both +1) may swap heights, and a marker marked 0 is never compared.
  EXPECT_TRUE(KeepsOrderUpAndDown(Points{{16, 5}, {48, -3}, {32, -6}}, kNeutralEye, kSides, 0.25));
  EXPECT_TRUE(KeepsOrderUpAndDown(Points{{16, 0}, {48, 1}, {32, 9}}, kNeutralEye,
                                  std::vector<int>{1, 1, 0}, 0.25));
  EXPECT_THROW(KeepsOrderUpAndDown(kNeutralEye, kNeutralEye, std::vector<int>{1, -1}, 0.25), Error);
}

}  // namespace
}  // namespace facecap
