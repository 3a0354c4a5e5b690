#include "facecap/detect/rim_ellipse_fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <span>

#include "facecap/detect/bilinear_grey.h"

namespace facecap {
namespace {

// Samples along a ray: kRimSamples, kSampleStepPx apart, centred on the rim that the moments
// predict in the ray's direction (the moments of the saturated weights put it within a pixel of
// the rim). The crossing is interpolated linearly between two samples: it lies halfway up the
// blurred rim, where the profile is straight (its inflection).
constexpr int kRimSamples = 5;
constexpr double kSampleStepPx = 0.5;
// The skin's level beside the rim is read first kOutsideRimPx beyond the predicted rim, then
// kSkinBeyondRimPx beyond the crossing that gives, for the crossing again (from the same
// samples): the blurred disc has faded there (defocus of ~0.7 px and the pixel's width), and a
// feature 3 px beyond the rim is not reached. The second reading makes the crossing follow the
// rim where the start is off by half a pixel.
constexpr double kOutsideRimPx = 2.0;
constexpr double kSkinBeyondRimPx = 1.6;
// A ray whose disc stands less than this above the skin read beyond it has run into something
// as bright as the marker (a lip joined to it, a neighbour).
constexpr double kMinRimStep = 15;
// Points farther than this from the first ellipse are dropped before the second fit.
constexpr double kMaxRimResidualPx = 0.35;

struct RimPoint {
  double x = 0, y = 0;  // Relative to the start centroid.
};

// The rays' directions, evenly spread.
struct RayDirections {
  std::array<double, kRimRays> dx, dy;
  RayDirections() {
    for (int k = 0; k < kRimRays; ++k) {
      dx[k] = std::cos(2 * std::numbers::pi * k / kRimRays);
      dy[k] = std::sin(2 * std::numbers::pi * k / kRimRays);
    }
  }
};

bool Inside(const cv::Mat& grey, double x, double y) {
  return x >= 0 && y >= 0 && x <= grey.cols - 1.001 && y <= grey.rows - 1.001;
}

using Conic = Eigen::Matrix<double, 5, 1>;

// The conic A x^2 + B x y + C y^2 + D x + E y = 1 through `points` by least squares (the
// centroid lies inside the rim, so the conic does not pass through the origin and the
// normalisation by 1 holds), from the normal equations. False where they are singular.
bool FitConic(std::span<const RimPoint> points, Conic* conic) {
  Eigen::Matrix<double, 5, 5> normal = Eigen::Matrix<double, 5, 5>::Zero();
  Conic right = Conic::Zero();
  for (const RimPoint& p : points) {
    const Conic row(p.x * p.x, p.x * p.y, p.y * p.y, p.x, p.y);
    normal.selfadjointView<Eigen::Lower>().rankUpdate(row);
    right += row;
  }
  const Eigen::LLT<Eigen::Matrix<double, 5, 5>, Eigen::Lower> cholesky(normal);
  if (cholesky.info() != Eigen::Success) return false;
  *conic = cholesky.solve(right);
  return conic->allFinite();
}

// Distance of a point from the conic, to first order: the conic's value over its gradient.
double ConicDistance(const Conic& q, const RimPoint& p) {
  const double value =
      q[0] * p.x * p.x + q[1] * p.x * p.y + q[2] * p.y * p.y + q[3] * p.x + q[4] * p.y - 1;
  const double gx = 2 * q[0] * p.x + q[1] * p.y + q[3], gy = q[1] * p.x + 2 * q[2] * p.y + q[4];
  return std::abs(value) / std::max(std::sqrt(gx * gx + gy * gy), 1e-12);
}

// The ellipse's centre: where the conic's gradient vanishes. False for a conic that is not an
// ellipse.
bool EllipseCentre(const Conic& q, double* x, double* y) {
  const double det = 4 * q[0] * q[2] - q[1] * q[1];
  if (!(det > 0) || q[0] <= 0) return false;
  *x = (q[1] * q[4] - 2 * q[2] * q[3]) / det;
  *y = (q[1] * q[3] - 2 * q[0] * q[4]) / det;
  return true;
}

}  // namespace

bool FitRimEllipseCentre(const cv::Mat& grey, const CentroidMoments& start, MarkerPolarity polarity,
                         double* x_px, double* y_px) {
  // The moments of a uniform ellipse are a quarter of its squared semi-axes: the rim lies where
  // d^T (4 M)^-1 d = 1 along a direction d from the centre.
  const double det = start.uu * start.vv - start.uv * start.uv;
  if (!(det > 0)) return false;
  const double iuu = start.vv / (4 * det), iuv = -start.uv / (4 * det), ivv = start.uu / (4 * det);
  const double sign = polarity == MarkerPolarity::kBright ? 1.0 : -1.0;

  // Per ray: the crossing of the level halfway from the grey at the centroid to the skin's.
  static const RayDirections directions;
  const auto grey_at = [&](double x, double y) { return sign * BilinearGrey(grey, x, y); };
  const double inner = grey_at(start.x_px, start.y_px);
  std::array<RimPoint, kRimRays> points;
  int point_count = 0;
  for (int k = 0; k < kRimRays; ++k) {
    const double dx = directions.dx[k], dy = directions.dy[k];
    const double radius = 1 / std::sqrt(iuu * dx * dx + 2 * iuv * dx * dy + ivv * dy * dy);
    const double t_begin = std::max(0.0, radius - 0.5 * (kRimSamples - 1) * kSampleStepPx);
    const double t_out = radius + kOutsideRimPx;
    if (!Inside(grey, start.x_px + t_begin * dx, start.y_px + t_begin * dy) ||
        !Inside(grey, start.x_px + t_out * dx, start.y_px + t_out * dy))
      continue;
    std::array<double, kRimSamples> samples;
    for (int i = 0; i < kRimSamples; ++i) {
      const double t = t_begin + i * kSampleStepPx;
      samples[i] = grey_at(start.x_px + t * dx, start.y_px + t * dy);
    }
    // The crossing of the level halfway from `inner` to the grey at t_skin, or -1.
    const auto crossing = [&](double t_skin) {
      const double skin = grey_at(start.x_px + t_skin * dx, start.y_px + t_skin * dy);
      if (inner - skin < kMinRimStep) return -1.0;
      const double level = 0.5 * (inner + skin);
      int i = 1;
      while (i < kRimSamples && !(samples[i] < level && samples[i - 1] >= level)) ++i;
      if (i == kRimSamples) return -1.0;
      return t_begin +
             (i - 1 + (samples[i - 1] - level) / (samples[i - 1] - samples[i])) * kSampleStepPx;
    };
    const double first = crossing(t_out);
    if (first < 0 || !Inside(grey, start.x_px + (first + kSkinBeyondRimPx) * dx,
                             start.y_px + (first + kSkinBeyondRimPx) * dy))
      continue;
    const double t = crossing(first + kSkinBeyondRimPx);
    if (t < 0) continue;
    points[point_count++] = {t * dx, t * dy};
  }
  if (point_count < kMinRimPoints) return false;

  Conic conic;
  if (!FitConic(std::span(points.data(), point_count), &conic)) return false;
  const auto kept_end = std::remove_if(
      points.begin(), points.begin() + point_count,
      [&](const RimPoint& p) { return ConicDistance(conic, p) > kMaxRimResidualPx; });
  const int kept = static_cast<int>(kept_end - points.begin());
  if (kept < kMinRimPoints) return false;
  if (kept < point_count && !FitConic(std::span(points.data(), kept), &conic)) return false;
  double cx = 0, cy = 0;
  if (!EllipseCentre(conic, &cx, &cy) || std::hypot(cx, cy) > kMaxRimShiftPx) return false;
  *x_px = start.x_px + cx;
  *y_px = start.y_px + cy;
  return true;
}

}  // namespace facecap
