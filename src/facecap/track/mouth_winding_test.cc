#include "facecap/track/mouth_winding.h"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "facecap/util/error.h"

namespace facecap {
namespace {

// The neutral mouth of the default layout in the face plane (x toward the subject's left, y up),
// in the hexagon's order: left corner, upper lip left and right, right corner, lower lip right
// and left.
const std::vector<Eigen::Vector2d> kNeutral = {{20, -3},  {10, 0},     {-10, 0},
                                               {-20, -3}, {-10, -7.5}, {10, -7.5}};

TEST(MouthWinding, KeepsTheNeutralAnOpenAndAMovedMouth) {
  EXPECT_TRUE(MouthKeepsItsWinding(kNeutral, kNeutral));
  std::vector<Eigen::Vector2d> open = kNeutral;
  for (int v : {4, 5}) open[v].y() -= 20;  // The jaw drops.
  EXPECT_TRUE(MouthKeepsItsWinding(open, kNeutral));
  std::vector<Eigen::Vector2d> smile = kNeutral;
  smile[0] += Eigen::Vector2d(4, 3);
  smile[3] += Eigen::Vector2d(-4, 3);
  EXPECT_TRUE(MouthKeepsItsWinding(smile, kNeutral));
}

TEST(MouthWinding, RejectsLipsGivenEachOthersPoints) {
  // Stress seed 14, frame 273: the corners lost, each upper lip marker on its lower lip's point
  // and the lower lips on the upper lips'.
  const std::vector<Eigen::Vector2d> neutral = {kNeutral[1], kNeutral[2], kNeutral[4], kNeutral[5]};
  const std::vector<Eigen::Vector2d> swapped = {kNeutral[5], kNeutral[4], kNeutral[2], kNeutral[1]};
  EXPECT_FALSE(MouthKeepsItsWinding(swapped, neutral));
  // One lip's points for both lips: nothing enclosed.
  const std::vector<Eigen::Vector2d> one_lip = {kNeutral[1], kNeutral[2], {-10, 0.3}, {10, 0.2}};
  EXPECT_FALSE(MouthKeepsItsWinding(one_lip, neutral));
  // The right way round, the lips a little closer than neutral: kept.
  const std::vector<Eigen::Vector2d> closer = {kNeutral[1], kNeutral[2], {-10, -5}, {10, -5}};
  EXPECT_TRUE(MouthKeepsItsWinding(closer, neutral));
}

TEST(MouthWinding, KeepsTheLipsInTheirOrderUpAndDown) {
  using Points = std::vector<Eigen::Vector2d>;
  // Stress seed 14, frame 273 as Case 3 serves it: the upper lip's left marker on the lower lip's
  // left point, the lower lip's right marker on its own: two markers, no area, one lip's height.
  const Points neutral = {kNeutral[1], kNeutral[5]};
  const std::vector<int> lips = {1, -1};
  EXPECT_FALSE(MouthKeepsItsWinding(Points{{10, -7.3}, kNeutral[5]}, neutral, lips));
  // Not told the lips, the function cannot see it.
  EXPECT_TRUE(MouthKeepsItsWinding(Points{{10, -7.3}, kNeutral[5]}, neutral));
  // The other way up.
  EXPECT_FALSE(MouthKeepsItsWinding(Points{kNeutral[5], kNeutral[1]}, neutral, lips));
  // The jaw dropped, or the lips pressed to half their gap: kept.
  EXPECT_TRUE(MouthKeepsItsWinding(Points{kNeutral[1], {10, -25}}, neutral, lips));
  EXPECT_TRUE(MouthKeepsItsWinding(Points{{10, -1}, {10, -4.75}}, neutral, lips));
  // A corner is not compared: a smile raises it above the upper lip's markers.
  EXPECT_TRUE(MouthKeepsItsWinding(Points{{24, 2}, kNeutral[5]}, Points{kNeutral[0], kNeutral[5]},
                                   std::vector<int>{0, -1}));
  // Among more markers, one pair out of order is enough.
  const std::vector<int> all_lips = {0, 1, 1, 0, -1, -1};
  Points open = kNeutral;
  for (int v : {4, 5}) open[v].y() -= 20;
  EXPECT_TRUE(MouthKeepsItsWinding(open, kNeutral, all_lips));
  open[1].y() = -27.5;  // The upper lip's left marker on the dropped lower lip.
  EXPECT_FALSE(MouthKeepsItsWinding(open, kNeutral, all_lips));
  EXPECT_THROW(MouthKeepsItsWinding(open, kNeutral, lips), Error);
}

TEST(MouthWinding, LeavesUndecidedWhatTooFewOrNearlyCollinearMarkersShow) {
  // Two markers of one lip: no area and no height to compare.
  EXPECT_TRUE(MouthKeepsItsWinding(std::vector<Eigen::Vector2d>{kNeutral[5], kNeutral[4]},
                                   std::vector<Eigen::Vector2d>{kNeutral[1], kNeutral[2]}));
  // A corner and the upper lip enclose 30 mm^2 on the neutral face: noise decides their winding.
  const std::vector<Eigen::Vector2d> neutral = {kNeutral[0], kNeutral[1], kNeutral[2]};
  const std::vector<Eigen::Vector2d> flipped = {{20, 3}, {10, 0}, {-10, 0}};
  EXPECT_TRUE(MouthKeepsItsWinding(flipped, neutral));
  MouthWindingOptions strict;
  strict.min_neutral_area_mm2 = 10;
  EXPECT_FALSE(MouthKeepsItsWinding(flipped, neutral, {}, strict));
}

TEST(MouthWinding, RejectsBadInput) {
  EXPECT_THROW(MouthKeepsItsWinding(kNeutral, std::span<const Eigen::Vector2d>(kNeutral).first(5)),
               Error);
  MouthWindingOptions options;
  options.min_area_share = -0.1;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.min_neutral_area_mm2 = 0;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.min_lip_gap_share = -1;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace facecap
