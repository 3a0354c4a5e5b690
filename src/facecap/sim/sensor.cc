#include "facecap/sim/sensor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "facecap/util/error.h"

namespace facecap {

void SensorOptions::Check() const {
  auto check = [](bool ok, const char* field, const char* what) {
    if (!ok) throw BadInput(std::string("sensor option ") + field, what);
  };
  check(vignetting >= 0 && vignetting < 1, "vignetting", "must be in [0, 1)");
  check(defocus_sigma_px >= 0 && defocus_sigma_px <= 10, "defocus_sigma_px", "must be in [0, 10]");
  check(read_noise_dn >= 0, "read_noise_dn", "must be >= 0");
  check(shot_noise_dn2_per_dn >= 0, "shot_noise_dn2_per_dn", "must be >= 0");
  check(black_level_dn >= 0 && black_level_dn < 64, "black_level_dn", "must be in [0, 64)");
}

Sensor::Sensor(const Camera& camera, const SensorOptions& options) : options_(options) {
  options_.Check();
  const int width = camera.image_width;
  const int height = camera.image_height;
  vignetting_gain_.create(height, width, CV_32FC1);
  double corner_r2 = 0;
  for (double x : {0.0, width - 1.0}) {
    for (double y : {0.0, height - 1.0}) {
      corner_r2 = std::max(corner_r2,
                           (x - camera.cx) * (x - camera.cx) + (y - camera.cy) * (y - camera.cy));
    }
  }
  for (int y = 0; y < height; ++y) {
    float* row = vignetting_gain_.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      const double r2 = (x - camera.cx) * (x - camera.cx) + (y - camera.cy) * (y - camera.cy);
      row[x] = static_cast<float>(1.0 - options_.vignetting * r2 / corner_r2);
    }
  }
  // Noise sigma per DN of signal, tabulated: one sqrt per level instead of one per pixel.
  for (int level = 0; level < 512; ++level) {
    noise_sigma_by_level_[level] = static_cast<float>(std::sqrt(
        options_.read_noise_dn * options_.read_noise_dn + options_.shot_noise_dn2_per_dn * level));
  }
}

cv::Mat Sensor::Expose(const cv::Mat& radiance, SimRandom& random) const {
  CV_Assert(radiance.type() == CV_32FC1 && radiance.size() == vignetting_gain_.size());
  cv::Mat signal;
  cv::multiply(radiance, vignetting_gain_, signal);
  if (options_.defocus_sigma_px > 0) {
    // OpenCV's separable Gaussian (SIMD) is the fastest blur at hand; the kernel covers +-2.5
    // sigma (99% of the weight).
    const int radius = std::max(1, static_cast<int>(std::ceil(2.5 * options_.defocus_sigma_px)));
    cv::GaussianBlur(signal, signal, cv::Size(2 * radius + 1, 2 * radius + 1),
                     options_.defocus_sigma_px, options_.defocus_sigma_px, cv::BORDER_REFLECT);
  }
  cv::Mat grey(radiance.size(), CV_8UC1);
  std::vector<float> noise(radiance.cols);
  const float black = static_cast<float>(options_.black_level_dn);
  for (int y = 0; y < radiance.rows; ++y) {
    const float* in = signal.ptr<float>(y);
    uint8_t* out = grey.ptr<uint8_t>(y);
    pixel_noise_.Fill(random, noise.data(), radiance.cols);
    for (int x = 0; x < radiance.cols; ++x) {
      const float value = std::max(in[x], 0.0f);
      const int level = std::min(static_cast<int>(value), 511);
      const float noisy = black + value + noise[x] * noise_sigma_by_level_[level];
      out[x] = static_cast<uint8_t>(std::clamp(noisy, 0.0f, 255.0f) + 0.5f);
    }
  }
  return grey;
}

}  // namespace facecap
