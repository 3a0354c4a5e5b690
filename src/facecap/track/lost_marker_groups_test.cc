#include "facecap/track/lost_marker_groups.h"

#include <gtest/gtest.h>

#include "facecap/track/point_registration.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// Stress take, seed 3, frame 66 (face frame, mm): the mouth corner and the nasolabial fold beside
// it were hidden for 38 frames while a smile faded, and both are predicted 7-8 mm out to the side.
const std::vector<Eigen::Vector3d> kPredicted = {{70.1, 61.9, 773.4},   // mouth corner
                                                 {77.5, 61.9, 776.6}};  // nasolabial fold
const Eigen::Vector3d kCornerPoint(62.5, 64.4, 770.3);
const Eigen::Vector3d kFoldPoint(70.3, 64.7, 774.1);

TEST(LostMarkerGroupsTest, MarkersLostTogetherTakeTheirOwnPointsNotTheirNeighbours) {
  const std::vector<Eigen::Vector3d> points = {kFoldPoint, {40, 30, 760}, kCornerPoint};
  // Each marker alone: the corner's gate holds the fold's point, and the fold finds nothing.
  const std::vector<int> alone = AssignToPredictions(kPredicted, points, 4.0);
  EXPECT_EQ(alone[0], 0);
  EXPECT_EQ(alone[1], -1);
  // Together: one offset puts both within 0.7 mm of their own points, and shows the swap.
  const LostMarkerGroups groups = AssignLostMarkersByGroup(kPredicted, points, alone);
  EXPECT_EQ(groups.decided, (std::vector<char>{1, 1}));
  EXPECT_EQ(groups.point_of_marker, (std::vector<int>{2, 0}));
}

TEST(LostMarkerGroupsTest, MarkersLostTogetherThatNoGateHoldsAreFoundAgain) {
  // A corner and a fold 8 mm apart, both predicted 8.5 mm off the same way, as after a long loss:
  // no point within 4 mm of either prediction, and it stays so while they are lost.
  const std::vector<Eigen::Vector3d> predicted = {{0, 0, 770}, {8, 0, 770}};
  const Eigen::Vector3d drift(-6, 6, 0);
  const std::vector<Eigen::Vector3d> points = {
      predicted[1] + drift, {40, 30, 760}, predicted[0] + drift};
  const std::vector<int> alone = AssignToPredictions(predicted, points, 4.0);
  EXPECT_EQ(alone, (std::vector<int>{-1, -1}));
  const LostMarkerGroups groups = AssignLostMarkersByGroup(predicted, points, alone);
  EXPECT_EQ(groups.decided, (std::vector<char>{1, 1}));
  EXPECT_EQ(groups.point_of_marker, (std::vector<int>{2, 0}));
}

TEST(LostMarkerGroupsTest, ARowThatLinesUpWithItsNeighboursPointsIsLeftAsItWas) {
  // Three lost markers in a row 8 mm apart, none holding a point, over four points in that row
  // 5 mm beside them: shifted by one spacing or not, three markers land on points, so the offset
  // cannot tell which are theirs.
  std::vector<Eigen::Vector3d> predicted, points;
  for (int k = 0; k < 3; ++k) predicted.push_back({8.0 * k, 0, 770});
  for (int k = -1; k < 3; ++k) points.push_back({8.0 * k + 4, 3, 770});
  const LostMarkerGroups groups =
      AssignLostMarkersByGroup(predicted, points, std::vector<int>{-1, -1, -1});
  EXPECT_EQ(groups.decided, (std::vector<char>{0, 0, 0}));
  EXPECT_EQ(groups.point_of_marker, (std::vector<int>{-1, -1, -1}));
}

TEST(LostMarkerGroupsTest, OneMarkerAloneIsLeftAsItWas) {
  const LostMarkerGroups groups = AssignLostMarkersByGroup(
      std::span(kPredicted).first(1), std::vector{kCornerPoint}, std::vector<int>{-1});
  EXPECT_EQ(groups.decided, (std::vector<char>{0}));
  EXPECT_EQ(groups.point_of_marker, (std::vector<int>{-1}));
}

TEST(LostMarkerGroupsTest, GroupsFarApartHaveTheirOwnOffsets) {
  // The mouth pair as above, and an eye pair 60 mm away, off by 5 mm the other way.
  std::vector<Eigen::Vector3d> predicted = kPredicted;
  predicted.push_back({30, 0, 760});
  predicted.push_back({36, 1, 760});
  const Eigen::Vector3d eye_offset(-1, 4.5, 2);
  const std::vector<Eigen::Vector3d> points = {predicted[3] + eye_offset, kCornerPoint,
                                               predicted[2] + eye_offset, kFoldPoint};
  // The mouth pair swapped, the eye pair not.
  const LostMarkerGroups groups =
      AssignLostMarkersByGroup(predicted, points, std::vector<int>{3, -1, 2, 0});
  EXPECT_EQ(groups.decided, (std::vector<char>{1, 1, 0, 0}));
  EXPECT_EQ(groups.point_of_marker, (std::vector<int>{1, 3, 2, 0}));
}

TEST(LostMarkerGroupsTest, AGroupMarkerWithoutAPointIsDecidedMissing) {
  // Three lost together, the third's point not seen: the offset of the two decides all three.
  std::vector<Eigen::Vector3d> predicted = kPredicted;
  predicted.push_back({74, 70, 775});
  const LostMarkerGroups groups = AssignLostMarkersByGroup(
      predicted, std::vector{kCornerPoint, kFoldPoint}, std::vector<int>{1, -1, 0});
  EXPECT_EQ(groups.decided, (std::vector<char>{1, 1, 1}));
  EXPECT_EQ(groups.point_of_marker, (std::vector<int>{0, 1, -1}));
}

TEST(LostMarkerGroupsTest, APointHeldOutsideTheGroupIsNotTaken) {
  // A third lost marker, 40 mm away and so outside the pair's group, holds the corner's point:
  // the pair is left as it was rather than given a point twice.
  std::vector<Eigen::Vector3d> predicted = kPredicted;
  predicted.push_back({30, 0, 760});
  const std::vector<Eigen::Vector3d> points = {kFoldPoint, kCornerPoint};
  const LostMarkerGroups groups =
      AssignLostMarkersByGroup(predicted, points, std::vector<int>{0, -1, 1});
  EXPECT_EQ(groups.decided, (std::vector<char>{0, 0, 0}));
  EXPECT_EQ(groups.point_of_marker, (std::vector<int>{0, -1, 1}));
}

// A marker coming back alone takes the one point near its prediction that has just appeared;
// not a point that lay free there in the last frame, nor one that another missing marker's
// prediction is as near, nor one of two, nor a point already taken.
TEST(LostMarkerGroupsTest, AMarkerComingBackAloneTakesTheNewPointNearIt) {
  const std::vector<Eigen::Vector3d> predicted = {{0, 0, 770}, {40, 0, 770}};
  const std::vector<Eigen::Vector3d> points = {{6, 0, 770}, {80, 0, 770}};
  const std::vector<char> both = {1, 1};
  const auto lone = [&](std::span<const Eigen::Vector3d> missing, std::span<const char> may_take,
                        std::vector<char> taken, std::span<const Eigen::Vector3d> before) {
    return AssignLonePoints(missing, may_take, points, std::move(taken), before, 9.0, 2.0);
  };
  EXPECT_EQ(lone(predicted, both, {0, 0}, {}), (std::vector<int>{0, -1}));
  // Not allowed to take, or the point taken already.
  EXPECT_EQ(lone(predicted, std::vector<char>{0, 1}, {0, 0}, {}), (std::vector<int>{-1, -1}));
  EXPECT_EQ(lone(predicted, both, {1, 0}, {}), (std::vector<int>{-1, -1}));
  // The point lay free there in the last frame.
  EXPECT_EQ(lone(predicted, both, {0, 0}, std::vector<Eigen::Vector3d>{{6.5, 0, 770}}),
            (std::vector<int>{-1, -1}));
  // Another missing marker predicted within the radius of the point.
  const std::vector<Eigen::Vector3d> neighbours = {{0, 0, 770}, {12, 0, 770}};
  EXPECT_EQ(lone(neighbours, std::vector<char>{1, 0}, {0, 0}, {}), (std::vector<int>{-1, -1}));
  // Two points near the prediction.
  const std::vector<Eigen::Vector3d> two = {{6, 0, 770}, {-6, 0, 770}};
  EXPECT_EQ(AssignLonePoints(predicted, both, two, {0, 0}, {}, 9.0, 2.0),
            (std::vector<int>{-1, -1}));
  EXPECT_THROW(AssignLonePoints(predicted, std::vector<char>{1}, points, {0, 0}, {}, 9.0, 2.0),
               Error);
}

TEST(LostMarkerGroupsTest, RejectsOptionsThatCannotTellNeighboursApart) {
  LostMarkerGroupOptions options;
  options.min_assigned = 1;
  EXPECT_THROW(AssignLostMarkersByGroup(kPredicted, std::vector{kCornerPoint},
                                        std::vector<int>{-1, -1}, options),
               Error);
  EXPECT_THROW(AssignLostMarkersByGroup(kPredicted, std::vector{kCornerPoint}, std::vector<int>{}),
               Error);
}

}  // namespace
}  // namespace facecap
