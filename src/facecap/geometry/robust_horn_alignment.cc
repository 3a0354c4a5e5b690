#include "facecap/geometry/robust_horn_alignment.h"

#include "facecap/geometry/cauchy_weights.h"

namespace facecap {

RobustHornAlignment AlignHornRobust(std::span<const Eigen::Vector3d> points_p,
                                    std::span<const Eigen::Vector3d> points_q,
                                    const RobustHornOptions& options) {
  RobustHornAlignment result;
  result.fit = AlignHorn(points_p, points_q);
  result.weights.assign(points_p.size(), 1.0);
  if (!result.fit.ok()) return result;
  std::vector<double> residuals(points_p.size());
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    for (size_t n = 0; n < points_p.size(); ++n) {
      residuals[n] = (result.fit.q_from_p * points_p[n] - points_q[n]).norm();
    }
    CauchyWeights(residuals, options.noise_mm, options.cauchy_c, result.weights);
    const HornAlignment refit = AlignHorn(points_p, points_q, result.weights);
    if (!refit.ok()) break;
    result.fit = refit;
  }
  return result;
}

}  // namespace facecap
