#include "facecap/detect/reference_marker_detector.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <optional>

#include "facecap/detect/faint_detections.h"
#include "facecap/detect/marker_cores.h"
#include "facecap/detect/rim_ellipse_fit.h"

namespace facecap {
namespace {

struct Pixel {
  int x, y;
};

int MedianMagnitudeThreshold(const cv::Mat_<int>& magnitude, const MarkerDetectorOptions& options) {
  std::vector<int> values;
  for (int y = 1; y + 1 < magnitude.rows; ++y)
    for (int x = 1; x + 1 < magnitude.cols; ++x) values.push_back(magnitude(y, x));
  if (values.empty()) return options.automatic_min_threshold;
  std::sort(values.begin(), values.end());
  const int median = values[(values.size() + 1) / 2 - 1];
  return std::clamp(static_cast<int>(std::lround(options.automatic_factor * median)),
                    options.automatic_min_threshold, options.automatic_max_threshold);
}

// Connected components of the pixels where mask == value, by breadth-first search.
std::vector<std::vector<Pixel>> Components(const cv::Mat_<uint8_t>& mask, uint8_t value,
                                           bool eight_connected) {
  cv::Mat_<uint8_t> seen(mask.size(), uint8_t{0});
  std::vector<std::vector<Pixel>> components;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask(y, x) != value || seen(y, x)) continue;
      std::vector<Pixel> pixels;
      std::deque<Pixel> queue{{x, y}};
      seen(y, x) = 1;
      while (!queue.empty()) {
        const Pixel p = queue.front();
        queue.pop_front();
        pixels.push_back(p);
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0) continue;
            if (!eight_connected && dx != 0 && dy != 0) continue;
            const int nx = p.x + dx, ny = p.y + dy;
            if (nx < 0 || ny < 0 || nx >= mask.cols || ny >= mask.rows) continue;
            if (mask(ny, nx) != value || seen(ny, nx)) continue;
            seen(ny, nx) = 1;
            queue.push_back({nx, ny});
          }
        }
      }
      components.push_back(pixels);
    }
  }
  return components;
}

}  // namespace

std::vector<MarkerDetection> ReferenceDetectMarkers(const cv::Mat& grey,
                                                    const MarkerDetectorOptions& options) {
  const int width = grey.cols, height = grey.rows;
  auto at = [&](int x, int y) { return static_cast<int>(grey.at<uint8_t>(y, x)); };

  // 3x3 Sobel, L1 magnitude; no gradient on the outermost pixels.
  cv::Mat_<int> magnitude(height, width, int{0});
  for (int y = 1; y + 1 < height; ++y) {
    for (int x = 1; x + 1 < width; ++x) {
      const int gx = (at(x + 1, y - 1) + 2 * at(x + 1, y) + at(x + 1, y + 1)) -
                     (at(x - 1, y - 1) + 2 * at(x - 1, y) + at(x - 1, y + 1));
      const int gy = (at(x - 1, y + 1) + 2 * at(x, y + 1) + at(x + 1, y + 1)) -
                     (at(x - 1, y - 1) + 2 * at(x, y - 1) + at(x + 1, y - 1));
      magnitude(y, x) = std::abs(gx) + std::abs(gy);
    }
  }
  const int threshold = options.threshold_mode == GradientThresholdMode::kFixed
                            ? options.gradient_threshold
                            : MedianMagnitudeThreshold(magnitude, options);
  // Marker-side edges: 16 x grey minus the [1 2 1] x [1 2 1] weighted sum of the 3x3
  // neighbourhood, beyond the margin in the marker's direction.
  const double sign = options.polarity == MarkerPolarity::kBright ? 1.0 : -1.0;
  const int side_margin = static_cast<int>(std::lround(16 * options.marker_side_margin));
  cv::Mat_<uint8_t> edge(height, width, uint8_t{0});
  for (int y = 1; y + 1 < height; ++y) {
    for (int x = 1; x + 1 < width; ++x) {
      int binomial = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          binomial += (2 - std::abs(dx)) * (2 - std::abs(dy)) * at(x + dx, y + dy);
      const int side = 16 * at(x, y) - binomial;
      const bool marker_side = !options.marker_side_edges || sign * side > side_margin;
      edge(y, x) = magnitude(y, x) >= threshold && marker_side ? 1 : 0;
    }
  }

  // Closing: 3x3 maximum, then 3x3 minimum, over the neighbours inside the image.
  cv::Mat_<uint8_t> closed = edge.clone();
  if (options.close_gaps) {
    cv::Mat_<uint8_t> dilated(height, width, uint8_t{0});
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        uint8_t value = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx >= 0 && ny >= 0 && nx < width && ny < height)
              value = std::max(value, edge(ny, nx));
          }
        dilated(y, x) = value;
      }
    }
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        uint8_t value = 1;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx >= 0 && ny >= 0 && nx < width && ny < height)
              value = std::min(value, dilated(ny, nx));
          }
        closed(y, x) = value;
      }
    }
  }

  // Interiors enclosed by edges of either side (with marker-side edges, no closing): every
  // background region (4-connected) of the whole ring's edges, of at most max_area_px pixels,
  // brighter (in the marker's direction) than its horizontal neighbours, at least half of which
  // are marker-side edges, joins the edges.
  if (options.marker_side_edges && !options.close_gaps) {
    cv::Mat_<uint8_t> either(height, width, uint8_t{0});
    for (int y = 1; y + 1 < height; ++y)
      for (int x = 1; x + 1 < width; ++x) either(y, x) = magnitude(y, x) >= threshold ? 1 : 0;
    for (const std::vector<Pixel>& region : Components(either, 0, false)) {
      if (static_cast<int>(region.size()) > options.max_area_px) continue;
      int64_t inside = 0, beside = 0, beside_count = 0, beside_marker_side = 0;
      for (const Pixel& p : region) {
        inside += at(p.x, p.y);
        for (const int x : {p.x - 1, p.x + 1}) {
          if (x < 0 || x >= width || either(p.y, x) == 0) continue;
          beside += at(x, p.y);
          ++beside_count;
          beside_marker_side += edge(p.y, x);
        }
      }
      const int64_t lift = inside * beside_count - beside * static_cast<int64_t>(region.size());
      if (beside_count == 0 || 2 * beside_marker_side < beside_count || sign * lift <= 0) continue;
      for (const Pixel& p : region) closed(p.y, p.x) = 1;
    }
  }

  // Interior fill: every background region (4-connected) of at most max_area_px pixels.
  cv::Mat_<uint8_t> filled = closed.clone();
  const std::vector<std::vector<Pixel>> background = Components(closed, 0, false);
  for (const std::vector<Pixel>& region : background) {
    if (static_cast<int>(region.size()) > options.max_area_px) continue;
    for (const Pixel& p : region) filled(p.y, p.x) = 1;
  }
  const std::vector<std::vector<Pixel>> regions = Components(filled, 1, true);
  cv::Mat_<int> label(height, width, -1);
  for (size_t r = 0; r < regions.size(); ++r)
    for (const Pixel& p : regions[r]) label(p.y, p.x) = static_cast<int>(r);
  // A region whose ring alone encloses a background region too large to fill is too large.
  std::vector<bool> too_large(regions.size(), false);
  for (const std::vector<Pixel>& region : background) {
    if (static_cast<int>(region.size()) <= options.max_area_px) continue;
    const bool touches_edge = std::any_of(region.begin(), region.end(), [&](const Pixel& p) {
      return p.x == 0 || p.y == 0 || p.x == width - 1 || p.y == height - 1;
    });
    if (touches_edge) continue;
    std::vector<int> neighbours;
    for (const Pixel& p : region)
      for (const int nx : {p.x - 1, p.x + 1})
        if (closed(p.y, nx)) neighbours.push_back(label(p.y, nx));
    std::sort(neighbours.begin(), neighbours.end());
    neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
    if (neighbours.size() == 1) too_large[neighbours[0]] = true;
  }

  const int grow = options.centroid_grow_px, ring = options.background_ring_px;
  // The measurement of `region`, a part of (or all of) labelled region `r`: nullopt where it
  // fails a check.
  const auto measure = [&](const std::vector<Pixel>& region, size_t r,
                           double* peak_contrast) -> std::optional<MarkerDetection> {
    const int area = static_cast<int>(region.size());
    int bx0 = width, by0 = height, bx1 = -1, by1 = -1;
    cv::Mat_<uint8_t> in_region(height, width, uint8_t{0});
    for (const Pixel& p : region) {
      bx0 = std::min(bx0, p.x);
      by0 = std::min(by0, p.y);
      bx1 = std::max(bx1, p.x);
      by1 = std::max(by1, p.y);
      in_region(p.y, p.x) = 1;
    }
    const double ox = 0.5 * (bx0 + bx1), oy = 0.5 * (by0 + by1);
    auto distance = [&](int x, int y) {
      int best = 1 << 20;
      for (const Pixel& p : region)
        best = std::min(best, std::max(std::abs(p.x - x), std::abs(p.y - y)));
      return best;
    };
    auto other_edge = [&](int x, int y) {
      return closed(y, x) == 1 && label(y, x) != static_cast<int>(r);
    };
    const int reach = grow + ring;
    std::vector<Pixel> ring_pixels, grown_pixels;
    for (int y = std::max(0, by0 - reach); y <= std::min(height - 1, by1 + reach); ++y) {
      for (int x = std::max(0, bx0 - reach); x <= std::min(width - 1, bx1 + reach); ++x) {
        const int d = distance(x, y);
        if (d <= grow) {
          if (!other_edge(x, y)) grown_pixels.push_back({x, y});
          continue;
        }
        if (d > reach || other_edge(x, y)) continue;
        bool next_to_other = false;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx >= 0 && ny >= 0 && nx < width && ny < height && other_edge(nx, ny))
              next_to_other = true;
          }
        if (!next_to_other) ring_pixels.push_back({x, y});
      }
    }
    if (ring_pixels.empty()) return std::nullopt;
    // Least squares over the ring, then again without the pixels beyond 3 robust sigmas of it.
    auto fit_plane = [&](const std::vector<Pixel>& pixels) {
      Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
      Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
      for (const Pixel& p : pixels) {
        const Eigen::Vector3d row(1.0, p.x - ox, p.y - oy);
        normal += row * row.transpose();
        rhs += row * at(p.x, p.y);
      }
      const double n = static_cast<double>(pixels.size());
      Eigen::Vector3d plane(rhs(0) / n, 0, 0);
      if (n >= 6 && std::abs(normal.determinant()) > 1e-6 * n * n * n)
        plane = normal.partialPivLu().solve(rhs);
      return plane;
    };
    auto plane_at = [](const Eigen::Vector3d& plane, double u, double v) {
      return plane(0) + plane(1) * u + plane(2) * v;
    };
    Eigen::Vector3d plane = fit_plane(ring_pixels);
    std::vector<double> residuals;
    for (const Pixel& p : ring_pixels)
      residuals.push_back(std::abs(at(p.x, p.y) - plane_at(plane, p.x - ox, p.y - oy)));
    std::sort(residuals.begin(), residuals.end());
    const double limit = std::max(3.0 * 1.4826 * residuals[residuals.size() / 2], 3.0);
    std::vector<Pixel> kept;
    for (const Pixel& p : ring_pixels)
      if (std::abs(at(p.x, p.y) - plane_at(plane, p.x - ox, p.y - oy)) <= limit) kept.push_back(p);
    plane = kept.empty() ? Eigen::Vector3d::Zero() : fit_plane(kept);

    // Weights by the disc's coverage of a pixel: contrast over the step from the background to
    // the region's brightest grey.
    double plateau = -256;
    for (const Pixel& p : region) plateau = std::max(plateau, sign * at(p.x, p.y));
    double w_sum = 0;
    Eigen::Vector2d w_first = Eigen::Vector2d::Zero();
    Eigen::Matrix2d w_second = Eigen::Matrix2d::Zero();
    for (const Pixel& p : grown_pixels) {
      const Eigen::Vector2d uv(p.x - ox, p.y - oy);
      const double background = sign * plane_at(plane, uv.x(), uv.y());
      const double step = plateau - background;
      if (step < 4) continue;  // Coverage lost in noise (marker_detector.cc, kMinCoverageStep).
      const double coverage = (sign * at(p.x, p.y) - background) / step;
      const double weight = std::clamp(coverage - options.weight_floor, 0.0,
                                       options.weight_saturation - options.weight_floor);
      w_sum += weight;
      w_first += weight * uv;
      w_second += weight * uv * uv.transpose();
    }
    if (!(w_sum > 0)) return std::nullopt;
    const Eigen::Vector2d centroid_uv = w_first / w_sum;
    MarkerDetection detection;
    detection.x_px = ox + centroid_uv.x();
    detection.y_px = oy + centroid_uv.y();
    const int px0 = std::max(0, bx0 - reach - 1), px1 = std::min(width - 1, bx1 + reach + 1);
    const int py0 = std::max(0, by0 - reach - 1), py1 = std::min(height - 1, by1 + reach + 1);
    if (detection.x_px < px0 || detection.x_px > px1 || detection.y_px < py0 ||
        detection.y_px > py1)
      return std::nullopt;
    // Bilinear grey at the centroid.
    const int x0 = std::clamp(static_cast<int>(std::floor(detection.x_px)), 0, width - 2);
    const int y0 = std::clamp(static_cast<int>(std::floor(detection.y_px)), 0, height - 2);
    const double fx = detection.x_px - x0, fy = detection.y_px - y0;
    const double centre_grey = (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
                               fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
    detection.contrast = sign * (centre_grey - plane_at(plane, centroid_uv.x(), centroid_uv.y()));
    if (peak_contrast != nullptr)
      *peak_contrast = plateau - sign * plane_at(plane, centroid_uv.x(), centroid_uv.y());
    detection.grey = centre_grey;
    if (detection.contrast < options.min_contrast) return std::nullopt;
    if (IsFaintAndWeak(detection, options)) return std::nullopt;
    if (options.polarity == MarkerPolarity::kBright && centre_grey < options.min_centre_grey)
      return std::nullopt;
    if (options.polarity == MarkerPolarity::kDark && centre_grey > options.max_centre_grey)
      return std::nullopt;
    const Eigen::Matrix2d covariance = w_second / w_sum - centroid_uv * centroid_uv.transpose();
    const Eigen::Vector2d lambda =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance).eigenvalues();
    detection.roundness = lambda(1) > 0 ? std::sqrt(std::max(0.0, lambda(0)) / lambda(1)) : 0;
    if (detection.roundness < options.min_roundness) return std::nullopt;
    if (options.rim_fit)
      FitRimEllipseCentre(
          grey,
          {detection.x_px, detection.y_px, covariance(0, 0), covariance(0, 1), covariance(1, 1)},
          options.polarity, &detection.x_px, &detection.y_px);
    detection.area_px = area;
    detection.touches_image_border =
        bx0 <= 1 || by0 <= 1 || bx1 + 1 >= width - 1 || by1 + 1 >= height - 1;
    return detection;
  };

  std::vector<MarkerDetection> detections;
  MarkerCoresScratch cores_scratch;
  for (size_t r = 0; r < regions.size(); ++r) {
    const std::vector<Pixel>& region = regions[r];
    const int area = static_cast<int>(region.size());
    if (area < options.min_area_px || area > options.max_area_px || too_large[r]) continue;
    double peak_contrast = 0;
    const std::optional<MarkerDetection> whole = measure(region, r, &peak_contrast);
    if (whole &&
        (options.split_min_depth == 0 || whole->roundness >= options.split_below_roundness)) {
      detections.push_back(*whole);
      continue;
    }
    if (options.split_min_depth == 0 ||
        peak_contrast < options.min_contrast + 2 * options.split_min_depth) {
      if (whole) detections.push_back(*whole);
      continue;
    }
    // A region failing as a whole, or less round than split_below_roundness: each marker core
    // in it (marker_cores.h), grown by a pixel within the region, measured on its own.
    std::vector<CorePixel> core_pixels;
    for (const Pixel& p : region)
      core_pixels.push_back({p.x, p.y, sign > 0 ? at(p.x, p.y) : 255 - at(p.x, p.y)});
    const std::vector<std::vector<int>> cores =
        MarkerCores(core_pixels, options.split_min_depth, cores_scratch);
    if (cores.size() < 2) {
      if (whole) detections.push_back(*whole);
      continue;
    }
    const size_t before = detections.size();
    for (const std::vector<int>& core : cores) {
      std::vector<Pixel> part;
      for (const Pixel& p : region) {
        const bool near_core = std::any_of(core.begin(), core.end(), [&](int i) {
          return std::abs(core_pixels[i].x - p.x) <= 1 && std::abs(core_pixels[i].y - p.y) <= 1;
        });
        if (near_core) part.push_back(p);
      }
      if (static_cast<int>(part.size()) < options.min_area_px) continue;
      if (const std::optional<MarkerDetection> detection = measure(part, r, nullptr))
        detections.push_back(*detection);
    }
    if (whole && detections.size() == before) detections.push_back(*whole);
  }
  std::sort(detections.begin(), detections.end(), [](const auto& a, const auto& b) {
    return a.y_px != b.y_px ? a.y_px < b.y_px : a.x_px < b.x_px;
  });
  return detections;
}

}  // namespace facecap
