#pragma once

// Image formation after the optics have delivered radiance: vignetting, defocus blur, shot and
// read noise, 8-bit quantisation. Radiance images are CV_32FC1 in digital numbers (DN, 0-255
// scale) as a pixel at the image centre would record them without noise.

#include <opencv2/core.hpp>

#include "facecap/camera/camera.h"
#include "facecap/sim/random.h"

namespace facecap {

struct SensorOptions {
  // Brightness lost at the image corner farthest from the principal point (0 = none); the gain
  // falls as 1 - vignetting * (r / r_corner)^2, near the cos^4 law of a real lens at these angles.
  double vignetting = 0.3;
  // Standard deviation of the Gaussian point spread of defocus, in pixels (0 = sharp).
  double defocus_sigma_px = 0.7;
  // Signal-independent read noise, DN.
  double read_noise_dn = 1.5;
  // Shot noise: variance grows by this many DN^2 per DN of signal (Poisson photon counts seen
  // through the sensor's gain; 0.05 gives 3 DN of noise at 180 DN).
  double shot_noise_dn2_per_dn = 0.05;
  // Offset the sensor adds so that noise in black stays visible instead of clipping at 0.
  double black_level_dn = 3;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the option.
};

class Sensor {
 public:
  Sensor(const Camera& camera, const SensorOptions& options);

  // Radiance (CV_32FC1, the camera's size) -> 8-bit grey. Consumes `random`; the same radiance
  // and generator state give the same bytes.
  cv::Mat Expose(const cv::Mat& radiance, SimRandom& random) const;

  const SensorOptions& options() const { return options_; }

 private:
  SensorOptions options_;
  cv::Mat vignetting_gain_;  // CV_32FC1
  float noise_sigma_by_level_[512];
  PixelNoise pixel_noise_;
};

}  // namespace facecap
