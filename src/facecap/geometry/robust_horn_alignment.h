#pragma once

// Horn's method made robust by iteratively reweighted least squares: the final head pose from
// the matched rigid markers (paper section 4, NOTES.md 4.2) should not lean towards one marker
// whose point came out a millimetre or two off (a blob merged with a neighbour in one view, a
// steep view's poor centroid), as plain least squares does with a handful of markers.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "facecap/geometry/horn_alignment.h"

namespace facecap {

struct RobustHornOptions {
  // The residual a good pair shows (mm; the rigid markers' points on the standard take agree to
  // about 0.2 mm): the Cauchy scale never falls below it, so that pairs that all agree to the
  // noise keep most of their weight.
  double noise_mm = 0.2;
  // Cauchy weights w = 1 / (1 + (r / (cauchy_c s))^2), s = max(noise_mm, 1.4826 x the median
  // residual). 1 rather than the textbook 2.385 (95% efficiency on Gaussian residuals): with
  // eight markers or fewer a point 1 mm off must weigh little (1/26 here), and the standard
  // take's head pose came out 0.146 deg RMS against 0.161 deg at 2.385.
  double cauchy_c = 1.0;
  int iterations = 5;
};

struct RobustHornAlignment {
  HornAlignment fit;            // The last weighted fit; its rms_residual is weighted.
  std::vector<double> weights;  // Per pair, in [0, 1].
};

// Starts from plain Horn (all weights 1) and refits with Cauchy weights of the residuals.
// Preconditions as AlignHorn's; a failing fit is returned as it failed.
RobustHornAlignment AlignHornRobust(std::span<const Eigen::Vector3d> points_p,
                                    std::span<const Eigen::Vector3d> points_q,
                                    const RobustHornOptions& options = {});

}  // namespace facecap
