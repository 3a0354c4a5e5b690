#include "facecap/geometry/cauchy_weights.h"

#include <gtest/gtest.h>

#include <vector>

namespace facecap {
namespace {

// Against the formula worked by hand: the median residual of {0, 0.1, 0.2, 5} is 0.2 (the upper
// of the middle pair), 1.4826 x 0.2 = 0.297 falls below the floor 0.3, so s = 0.3.
TEST(CauchyWeights, FollowTheFormulaWithTheNoiseFloorAsTheScale) {
  const std::vector<double> residuals = {0.0, 0.1, 0.2, 5.0};
  std::vector<double> weights(residuals.size());
  CauchyWeights(residuals, 0.3, 1.0, weights);
  for (size_t n = 0; n < residuals.size(); ++n) {
    const double u = residuals[n] / 0.3;
    EXPECT_DOUBLE_EQ(weights[n], 1.0 / (1.0 + u * u)) << n;
  }
}

// Residuals spread wider than the floor: the scale is c x 1.4826 x their median.
TEST(CauchyWeights, TheScaleFollowsTheMedianAboveTheFloor) {
  const std::vector<double> residuals = {1.0, 2.0, 3.0};
  std::vector<double> weights(residuals.size());
  CauchyWeights(residuals, 0.1, 2.0, weights);
  const double scale = 2.0 * 1.4826 * 2.0;
  for (size_t n = 0; n < residuals.size(); ++n) {
    const double u = residuals[n] / scale;
    EXPECT_DOUBLE_EQ(weights[n], 1.0 / (1.0 + u * u)) << n;
  }
}

}  // namespace
}  // namespace facecap
