#include "facecap/geometry/cauchy_weights.h"

#include <algorithm>
#include <vector>

namespace facecap {

void CauchyWeights(std::span<const double> residuals, double noise_floor, double c,
                   std::span<double> weights) {
  if (residuals.empty()) return;
  std::vector<double> sorted(residuals.begin(), residuals.end());
  const auto middle = sorted.begin() + sorted.size() / 2;
  std::nth_element(sorted.begin(), middle, sorted.end());
  const double scale = c * std::max(noise_floor, 1.4826 * *middle);
  for (size_t n = 0; n < residuals.size(); ++n) {
    const double u = residuals[n] / scale;
    weights[n] = 1.0 / (1.0 + u * u);
  }
}

}  // namespace facecap
