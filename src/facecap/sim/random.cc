#include "facecap/sim/random.h"

#include <cmath>
#include <numbers>

namespace facecap {

double SimRandom::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // 1 - Uniform() lies in (0, 1], so the logarithm is finite.
  const double radius = std::sqrt(-2.0 * std::log(1.0 - Uniform()));
  const double angle = 2.0 * std::numbers::pi * Uniform();
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

namespace {

// Inverse of the standard normal CDF by bisection on std::erfc: run once per table entry, so
// speed does not matter and the result is accurate to double precision.
double InverseNormalCdf(double p) {
  double low = -10, high = 10;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (low + high);
    const double cdf = 0.5 * std::erfc(-mid / std::numbers::sqrt2);
    (cdf < p ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

}  // namespace

PixelNoise::PixelNoise() {
  for (int i = 0; i < 4096; ++i) {
    table_[i] = static_cast<float>(InverseNormalCdf((i + 0.5) / 4096.0));
  }
}

void PixelNoise::Fill(SimRandom& random, float* samples, int count) const {
  int i = 0;
  while (i < count) {
    uint64_t bits = random.Bits();
    for (int k = 0; k < 5 && i < count; ++k, ++i) {
      samples[i] = table_[bits & 4095];
      bits >>= 12;
    }
  }
}

}  // namespace facecap
