#pragma once

// Synthetic marker images with known sub-pixel centres, for the detector's tests and benchmarks
// when no simulated take is at hand: anti-aliased discs and ellipses (supersampled coverage) on a
// shaded background with a gradient and vignetting, optional dark occluders, Gaussian blur
// (defocus) and Gaussian noise; 8-bit grey. Deterministic for a given seed.

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace facecap {

struct SyntheticMarker {
  double x_px = 0;  // Centre, image coordinates (pixel centres at integers).
  double y_px = 0;
  double radius_px = 4.5;  // Semi-major axis.
  double aspect = 1.0;     // Semi-minor / semi-major: < 1 for a slanted disc.
  double angle_rad = 0;    // Direction of the major axis from the image x axis.
  double contrast = 100;   // Grey levels above the background (negative: a dark marker).
};

struct SyntheticImageOptions {
  int width = 640;
  int height = 480;
  double background_grey = 100;
  double gradient_x = 0.04;  // Grey levels per pixel across the image (shading).
  double gradient_y = -0.03;
  double vignetting = 0.25;  // Fractional darkening at the image corners (1 - v r^2 / r_corner^2).
  double blur_sigma = 0.6;   // Gaussian defocus in pixels; 0: none.
  double noise_sigma = 2.0;  // Gaussian noise in grey levels; 0: none.
  int supersampling = 16;    // Sub-samples per pixel side for the anti-aliased coverage.
  std::vector<cv::Rect2d> occluders;  // Dark rectangles drawn over the markers.
  double occluder_grey = 20;
  uint32_t seed = 1;
};

// Renders `markers` (drawn in order) as described above.
cv::Mat RenderSyntheticMarkers(const SyntheticImageOptions& options,
                               const std::vector<SyntheticMarker>& markers);

// `count` markers of radius `radius_px` at random sub-pixel positions inside the image, at least
// `margin_px` from its edges and `spacing_px` apart (centre to centre); fewer when they do not
// fit. A share `ellipse_fraction` of them are slanted (aspect in [0.5, 0.9], random angle).
std::vector<SyntheticMarker> ScatterSyntheticMarkers(int count, int width, int height,
                                                     double radius_px, double spacing_px,
                                                     double margin_px, double ellipse_fraction,
                                                     uint32_t seed);

}  // namespace facecap
