#include "facecap/geometry/robust_horn_alignment.h"

#include <algorithm>

namespace facecap {

RobustHornAlignment AlignHornRobust(std::span<const Eigen::Vector3d> points_p,
                                    std::span<const Eigen::Vector3d> points_q,
                                    const RobustHornOptions& options) {
  RobustHornAlignment result;
  result.fit = AlignHorn(points_p, points_q);
  result.weights.assign(points_p.size(), 1.0);
  if (!result.fit.ok()) return result;
  std::vector<double> residuals(points_p.size()), sorted;
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    for (size_t n = 0; n < points_p.size(); ++n) {
      residuals[n] = (result.fit.q_from_p * points_p[n] - points_q[n]).norm();
    }
    sorted = residuals;
    const auto middle = sorted.begin() + sorted.size() / 2;
    std::nth_element(sorted.begin(), middle, sorted.end());
    const double scale = options.cauchy_c * std::max(options.noise_mm, 1.4826 * *middle);
    for (size_t n = 0; n < points_p.size(); ++n) {
      const double u = residuals[n] / scale;
      result.weights[n] = 1.0 / (1.0 + u * u);
    }
    const HornAlignment refit = AlignHorn(points_p, points_q, result.weights);
    if (!refit.ok()) break;
    result.fit = refit;
  }
  return result;
}

}  // namespace facecap
