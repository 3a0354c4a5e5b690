#include "facecap/face/eye_status.h"

#include <gtest/gtest.h>

#include <cmath>

#include "facecap/util/error.h"

namespace facecap {
namespace {

TEST(ClassifyEye, ThresholdsAtTheirBoundaries) {
  for (const double neutral : {3.0, 7.3, 10.0, 12.9}) {
    // d_e' = 0.8 d_e is open, just below is semi-open; d_e' = 0.6 d_e is semi-open, just
    // below is closed (NOTES.md 5.2).
    const double open_edge = 0.8 * neutral;
    const double closed_edge = 0.6 * neutral;
    EXPECT_EQ(ClassifyEye(neutral, open_edge).state, EyeState::kOpen);
    EXPECT_EQ(ClassifyEye(neutral, std::nextafter(open_edge, 0.0)).state, EyeState::kSemiOpen);
    EXPECT_EQ(ClassifyEye(neutral, closed_edge).state, EyeState::kSemiOpen);
    EXPECT_EQ(ClassifyEye(neutral, std::nextafter(closed_edge, 0.0)).state, EyeState::kClosed);
    EXPECT_EQ(ClassifyEye(neutral, 1.3 * neutral).state, EyeState::kOpen);
    EXPECT_EQ(ClassifyEye(neutral, 0.0).state, EyeState::kClosed);
    EXPECT_DOUBLE_EQ(ClassifyEye(neutral, 0.7 * neutral).ratio, 0.7);
  }
}

TEST(ClassifyEye, FromLidPositions) {
  const EyeStatus status =
      ClassifyEye(10.0, Eigen::Vector3d(1, 5, 2), Eigen::Vector3d(1, -1.5, 2));  // 6.5 mm.
  EXPECT_EQ(status.state, EyeState::kSemiOpen);
  EXPECT_DOUBLE_EQ(status.ratio, 0.65);
  EXPECT_EQ(EyeStateName(status.state), "semi-open");
}

TEST(ClassifyEye, RejectsBadInput) {
  EXPECT_THROW(ClassifyEye(0.0, 1.0), Error);
  EXPECT_THROW(ClassifyEye(10.0, -1.0), Error);
  EXPECT_THROW(ClassifyEye(10.0, std::nan("")), Error);
  EyeStatusOptions options;
  options.closed_ratio = 0.9;
  EXPECT_THROW(ClassifyEye(10.0, 5.0, options), Error);
}

}  // namespace
}  // namespace facecap
