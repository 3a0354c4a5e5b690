#pragma once

// Cauchy weights for iteratively reweighted least squares, shared by the robust fits of the
// head pose (robust_horn_alignment.h on 3-D points, camera/rigid_pose_refinement.h on image
// observations): w = 1 / (1 + (r / s)^2) with s = c x max(noise_floor, 1.4826 x the median
// residual). The median makes the scale follow the fit's own spread, the floor keeps pairs that
// agree to the noise from being told apart by it.

#include <span>

namespace facecap {

// residuals >= 0 and weights of the same size; noise_floor > 0, c > 0.
void CauchyWeights(std::span<const double> residuals, double noise_floor, double c,
                   std::span<double> weights);

}  // namespace facecap
