#pragma once

// Robust average of noisy estimates of one rigid transform, e.g. cam_j_from_cam_i from every
// board view two cameras share.

#include <vector>

#include "facecap/geometry/rigid3.h"

namespace facecap {

// The medoid rotation (least summed angle to the others) rejects gross outliers (a board whose
// corners one camera numbered differently, a bad PnP); samples within max(3 x the median angle
// to the medoid, 0.5 deg) are kept, their rotations averaged (chordal L2 mean: the SVD
// projection of the summed matrices) and their translations taken as the per-axis median.
// `samples` must not be empty.
Rigid3 RobustAveragePose(const std::vector<Rigid3>& samples);

}  // namespace facecap
