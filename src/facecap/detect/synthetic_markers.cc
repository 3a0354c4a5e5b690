#include "facecap/detect/synthetic_markers.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace facecap {

cv::Mat RenderSyntheticMarkers(const SyntheticImageOptions& options,
                               const std::vector<SyntheticMarker>& markers) {
  const int width = options.width, height = options.height;
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  const double corner2 = cx * cx + cy * cy;
  cv::Mat_<float> shade(height, width);   // Illumination factor: vignetting.
  cv::Mat_<float> albedo(height, width);  // Skin grey with its gradient, then the markers.
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      shade(y, x) = static_cast<float>(1.0 - options.vignetting * r2 / corner2);
      albedo(y, x) = static_cast<float>(options.background_grey + options.gradient_x * (x - cx) +
                                        options.gradient_y * (y - cy));
    }
  }
  // Coverage of each pixel by the ellipse from n x n sub-samples placed symmetrically about the
  // pixel centre, so that the coverage's centroid is the ellipse's centre to well under 0.01 px.
  const int n = std::max(options.supersampling, 1);
  for (const SyntheticMarker& marker : markers) {
    const double a = marker.radius_px, b = marker.radius_px * marker.aspect;
    const double c = std::cos(marker.angle_rad), s = std::sin(marker.angle_rad);
    const int x0 = std::max(0, static_cast<int>(std::floor(marker.x_px - a - 1)));
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(marker.x_px + a + 1)));
    const int y0 = std::max(0, static_cast<int>(std::floor(marker.y_px - a - 1)));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(marker.y_px + a + 1)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        int inside = 0;
        for (int j = 0; j < n; ++j) {
          const double dy = y + (j + 0.5) / n - 0.5 - marker.y_px;
          for (int i = 0; i < n; ++i) {
            const double dx = x + (i + 0.5) / n - 0.5 - marker.x_px;
            const double along = (c * dx + s * dy) / a, across = (-s * dx + c * dy) / b;
            if (along * along + across * across <= 1.0) ++inside;
          }
        }
        albedo(y, x) += static_cast<float>(marker.contrast * inside / (n * n));
      }
    }
  }
  for (const cv::Rect2d& occluder : options.occluders) {
    const int x0 = std::max(0, static_cast<int>(std::round(occluder.x)));
    const int y0 = std::max(0, static_cast<int>(std::round(occluder.y)));
    const int x1 = std::min(width, static_cast<int>(std::round(occluder.x + occluder.width)));
    const int y1 = std::min(height, static_cast<int>(std::round(occluder.y + occluder.height)));
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) albedo(y, x) = static_cast<float>(options.occluder_grey);
  }
  cv::Mat_<float> radiance = albedo.mul(shade);
  if (options.blur_sigma > 0)
    cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), options.blur_sigma, options.blur_sigma,
                     cv::BORDER_REFLECT);
  std::mt19937 rng(options.seed);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(options.noise_sigma));
  cv::Mat image(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    uint8_t* out = image.ptr<uint8_t>(y);
    for (int x = 0; x < width; ++x) {
      const float value = radiance(y, x) + (options.noise_sigma > 0 ? noise(rng) : 0.0f);
      out[x] = cv::saturate_cast<uint8_t>(value);
    }
  }
  return image;
}

std::vector<SyntheticMarker> ScatterSyntheticMarkers(int count, int width, int height,
                                                     double radius_px, double spacing_px,
                                                     double margin_px, double ellipse_fraction,
                                                     uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> along_x(margin_px, width - 1 - margin_px);
  std::uniform_real_distribution<double> along_y(margin_px, height - 1 - margin_px);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SyntheticMarker> markers;
  for (int attempt = 0; attempt < 200 * count && static_cast<int>(markers.size()) < count;
       ++attempt) {
    SyntheticMarker marker;
    marker.x_px = along_x(rng);
    marker.y_px = along_y(rng);
    marker.radius_px = radius_px;
    const bool slanted = unit(rng) < ellipse_fraction;
    const double aspect = 0.5 + 0.4 * unit(rng);
    const double angle = M_PI * unit(rng);
    if (slanted) {
      marker.aspect = aspect;
      marker.angle_rad = angle;
    }
    const bool too_close = std::any_of(markers.begin(), markers.end(), [&](const auto& other) {
      return std::hypot(other.x_px - marker.x_px, other.y_px - marker.y_px) < spacing_px;
    });
    if (!too_close) markers.push_back(marker);
  }
  return markers;
}

}  // namespace facecap
