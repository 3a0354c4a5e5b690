#include "facecap/sim/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace facecap {
namespace {

TEST(SimRandomTest, SameSeedSameSequence) {
  SimRandom a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const double value = a.Normal();
    EXPECT_EQ(value, b.Normal());
    if (i == 0) {
      EXPECT_NE(value, c.Normal());
    }
  }
}

TEST(SimRandomTest, FirstDrawIsTheStandardsMt19937_64) {
  // The C++ standard fixes the 10000th output of a default-seeded std::mt19937_64.
  SimRandom random(5489u);
  uint64_t value = 0;
  for (int i = 0; i < 10000; ++i) value = random.Bits();
  EXPECT_EQ(value, 9981545732273789042ull);
}

TEST(SimRandomTest, UniformAndNormalHaveTheirMoments) {
  SimRandom random(1);
  constexpr int kCount = 200000;
  double sum = 0, sum2 = 0, normal_sum = 0, normal_sum2 = 0, normal_sum4 = 0;
  for (int i = 0; i < kCount; ++i) {
    const double u = random.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    const double n = random.Normal();
    normal_sum += n;
    normal_sum2 += n * n;
    normal_sum4 += n * n * n * n;
  }
  // Standard errors: mean of U(0,1) 0.29/sqrt(N) = 6.5e-4; normal variance 3.2e-3.
  EXPECT_NEAR(sum / kCount, 0.5, 3e-3);
  EXPECT_NEAR(sum2 / kCount - 0.25, 1.0 / 12, 3e-3);
  EXPECT_NEAR(normal_sum / kCount, 0.0, 1e-2);
  EXPECT_NEAR(normal_sum2 / kCount, 1.0, 1.5e-2);
  EXPECT_NEAR(normal_sum4 / kCount, 3.0, 0.1);  // Kurtosis of a normal.
}

TEST(PixelNoiseTest, SamplesFollowTheNormalCdf) {
  SimRandom random(9);
  PixelNoise noise;
  std::vector<float> samples(400000);
  noise.Fill(random, samples.data(), static_cast<int>(samples.size()));
  for (double x : {-2.0, -1.0, -0.3, 0.0, 0.5, 1.5}) {
    double below = 0;
    for (float s : samples) below += s < x ? 1 : 0;
    const double expected = 0.5 * std::erfc(-x / std::sqrt(2.0));
    EXPECT_NEAR(below / samples.size(), expected, 3e-3) << "at " << x;
  }
}

}  // namespace
}  // namespace facecap
