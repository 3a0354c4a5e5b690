#pragma once

// The centre of a marker's image from its rim (paper 3.2's sub-pixel centroid, refined): along
// rays from the weighted centroid, the points where the grey crosses the level halfway from the
// marker's (at the centroid) to the skin's just beyond the rim on that ray; an ellipse fitted to
// them, and its centre. Where the skin beside a marker is not a plane (a lid or a lip on one side,
// the dark eye or mouth two pixels beyond), the background that the weighted centroid subtracts
// is wrong on that side and the centroid moves by up to 0.3 px towards it. A blurred edge crosses
// the level halfway between the grey levels on its two sides at the edge itself, and each ray
// reads the skin on its own side.

#include <opencv2/core/mat.hpp>

#include "facecap/detect/marker_detector.h"

namespace facecap {

// A weighted centroid and its second moments (px^2), the start of the fit.
struct CentroidMoments {
  double x_px = 0, y_px = 0;
  double uu = 0, uv = 0, vv = 0;
};

// Fits the rim of the marker whose centroid and moments are `start` in `grey` (8-bit, one
// channel) and returns true with the ellipse's centre in *x_px, *y_px. False, leaving them
// alone, where too few rays find the rim (the marker cut by the image border or by something in
// front, or merged with a feature), where the points do not make an ellipse, or where its centre
// lies more than kMaxRimShiftPx from the centroid.
bool FitRimEllipseCentre(const cv::Mat& grey, const CentroidMoments& start, MarkerPolarity polarity,
                         double* x_px, double* y_px);

// 20 rays: 16 gave a centroid RMS of 0.0673 px on the standard take's first 100 frames, 20 and
// 24 gave 0.0663. About 1.2 us a marker (bench/detect_bench.cc: the full frame with and without
// the fit).
inline constexpr int kRimRays = 20;
inline constexpr int kMinRimPoints = 8;
inline constexpr double kMaxRimShiftPx = 1.0;

}  // namespace facecap
