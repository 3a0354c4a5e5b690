#include "facecap/detect/rim_ellipse_fit.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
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

// Where a sample's bilinear read stays inside the image: [0, cols - 1.001] x [0, rows - 1.001].
struct ReadableArea {
  double max_x, max_y;
  explicit ReadableArea(const cv::Mat& grey) : max_x(grey.cols - 1.001), max_y(grey.rows - 1.001) {}
  bool Inside(double x, double y) const { return x >= 0 && y >= 0 && x <= max_x && y <= max_y; }
};

// The rim's distance along each ray, d^T (4 M)^-1 d = 1 for the ray's direction d and the inverse
// moments (iuu, iuv, ivv) / 4: a loop of its own, without branches, that the compiler runs on
// several rays at a time (the same values, square roots and divisions being exact in any
// width); compiled like BilinearGreysInside.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void RimRadii(const double* dx, const double* dy, double iuu, double iuv, double ivv,
              double* radii) {
  for (int k = 0; k < kRimRays; ++k)
    radii[k] = 1 / std::sqrt(iuu * dx[k] * dx[k] + 2 * iuv * dx[k] * dy[k] + ivv * dy[k] * dy[k]);
}

// BilinearGrey (bilinear_grey.h) at n positions that lie in [0, cols - 1) x [0, rows - 1),
// without its clamps: the positions' pixels and weights in one pass, the four pixels of each in
// another (a byte gather, which no vector unit has), the interpolation in a third, so that the
// compiler keeps the first and the third in vector registers. The same arithmetic per position
// as BilinearGrey: the same values (the fit's 0.17 us a marker less). Also compiled for AVX2, as
// marker_detector.cc's row passes are.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void BilinearGreysInside(const cv::Mat& grey, const double* xs, const double* ys, int n,
                         double* greys) {
  constexpr int kMax = kRimRays * (kRimSamples + 1);
  std::array<int, kMax> column, row;
  std::array<double, kMax> fx, fy, p00, p01, p10, p11;
  for (int i = 0; i < n; ++i) {
    column[i] = static_cast<int>(xs[i]);
    row[i] = static_cast<int>(ys[i]);
    fx[i] = xs[i] - column[i];
    fy[i] = ys[i] - row[i];
  }
  const size_t step = grey.step[0];
  for (int i = 0; i < n; ++i) {
    const uint8_t* row0 = grey.ptr<uint8_t>(row[i]) + column[i];
    p00[i] = row0[0];
    p01[i] = row0[1];
    p10[i] = row0[step];
    p11[i] = row0[step + 1];
  }
  for (int i = 0; i < n; ++i) {
    const double top = (1 - fx[i]) * p00[i] + fx[i] * p01[i];
    const double bottom = (1 - fx[i]) * p10[i] + fx[i] * p11[i];
    greys[i] = (1 - fy[i]) * top + fy[i] * bottom;
  }
}

using Conic = Eigen::Matrix<double, 5, 1>;

// Solves a x = b for the symmetric positive definite 5x5 matrix a (its lower triangle read) by
// Cholesky's factorisation, written out for the fixed size: Eigen's LLT runs loops over
// dynamic blocks and computes the matrix's L1 norm for a condition estimate the fit does not
// use, and took a tenth of the rim fit's time. False where a is not positive definite.
bool SolveCholesky5(const std::array<std::array<double, 5>, 5>& a, const Conic& b, Conic* x) {
  std::array<std::array<double, 5>, 5> l;  // Lower triangle.
  for (int k = 0; k < 5; ++k) {
    double diagonal = a[k][k];
    for (int j = 0; j < k; ++j) diagonal -= l[k][j] * l[k][j];
    if (!(diagonal > 0)) return false;
    l[k][k] = std::sqrt(diagonal);
    for (int i = k + 1; i < 5; ++i) {
      double below = a[i][k];
      for (int j = 0; j < k; ++j) below -= l[i][j] * l[k][j];
      l[i][k] = below / l[k][k];
    }
  }
  Conic z;  // L z = b, then L^T x = z.
  for (int i = 0; i < 5; ++i) {
    double value = b[i];
    for (int j = 0; j < i; ++j) value -= l[i][j] * z[j];
    z[i] = value / l[i][i];
  }
  for (int i = 4; i >= 0; --i) {
    double value = z[i];
    for (int j = i + 1; j < 5; ++j) value -= l[j][i] * (*x)[j];
    (*x)[i] = value / l[i][i];
  }
  return true;
}

// The conic A x^2 + B x y + C y^2 + D x + E y = 1 through `points` by least squares (the
// centroid lies inside the rim, so the conic does not pass through the origin and the
// normalisation by 1 holds), from the normal equations. False where they are singular. The
// normal matrix holds only 12 distinct monomial sums; accumulating those, rather than a rank
// update of the 5x5 matrix per point, is what makes the fit cheap beside the rays' samples.
bool FitConic(std::span<const RimPoint> points, Conic* conic) {
  double x4 = 0, x3y = 0, x2y2 = 0, xy3 = 0, y4 = 0, x3 = 0, x2y = 0, xy2 = 0, y3 = 0, x2 = 0,
         xy = 0, y2 = 0, x1 = 0, y1 = 0;
  for (const RimPoint& p : points) {
    const double xx = p.x * p.x, xy_ = p.x * p.y, yy = p.y * p.y;
    x4 += xx * xx;
    x3y += xx * xy_;
    x2y2 += xx * yy;
    xy3 += xy_ * yy;
    y4 += yy * yy;
    x3 += xx * p.x;
    x2y += xx * p.y;
    xy2 += p.x * yy;
    y3 += yy * p.y;
    x2 += xx;
    xy += xy_;
    y2 += yy;
    x1 += p.x;
    y1 += p.y;
  }
  const std::array<std::array<double, 5>, 5> normal = {{{x4, x3y, x2y2, x3, x2y},
                                                        {x3y, x2y2, xy3, x2y, xy2},
                                                        {x2y2, xy3, y4, xy2, y3},
                                                        {x3, x2y, xy2, x2, xy},
                                                        {x2y, xy2, y3, xy, y2}}};
  const Conic right(x2, xy, y2, x1, y1);
  return SolveCholesky5(normal, right, conic) && conic->allFinite();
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

  // Per ray: the crossing of the level halfway from the grey at the centroid to the skin's. The
  // rays' sample positions are laid out first, all of them, and read in one batch
  // (BilinearGreysInside), the crossings found after: the reads then run in vector registers,
  // and the branches that find a crossing do not stall the reads of the next ray.
  static const RayDirections directions;
  const double inner = sign * BilinearGrey(grey, start.x_px, start.y_px);
  struct Ray {
    double dx = 0, dy = 0, t_begin = 0;
    std::array<double, kRimSamples> samples;
    double skin = 0;  // The grey kOutsideRimPx beyond the predicted rim.
  };
  std::array<Ray, kRimRays> rays;
  // Per ray, its kRimSamples samples and then the skin beyond them.
  constexpr int kReadsPerRay = kRimSamples + 1;
  std::array<double, kRimRays * kReadsPerRay> xs, ys, reads;
  std::array<double, kRimRays> radii;
  RimRadii(directions.dx.data(), directions.dy.data(), iuu, iuv, ivv, radii.data());
  const ReadableArea readable(grey);
  int ray_count = 0;
  for (int k = 0; k < kRimRays; ++k) {
    Ray& ray = rays[ray_count];
    ray.dx = directions.dx[k];
    ray.dy = directions.dy[k];
    const double dx = ray.dx, dy = ray.dy;
    const double radius = radii[k];
    ray.t_begin = std::max(0.0, radius - 0.5 * (kRimSamples - 1) * kSampleStepPx);
    const double t_out = radius + kOutsideRimPx;
    if (!readable.Inside(start.x_px + ray.t_begin * dx, start.y_px + ray.t_begin * dy) ||
        !readable.Inside(start.x_px + t_out * dx, start.y_px + t_out * dy))
      continue;
    double* x = xs.data() + ray_count * kReadsPerRay;
    double* y = ys.data() + ray_count * kReadsPerRay;
    for (int i = 0; i < kRimSamples; ++i) {
      const double t = ray.t_begin + i * kSampleStepPx;
      x[i] = start.x_px + t * dx;
      y[i] = start.y_px + t * dy;
    }
    x[kRimSamples] = start.x_px + t_out * dx;
    y[kRimSamples] = start.y_px + t_out * dy;
    ++ray_count;
  }
  // Every sample lies on a ray checked to be inside the image.
  BilinearGreysInside(grey, xs.data(), ys.data(), ray_count * kReadsPerRay, reads.data());
  for (int r = 0; r < ray_count; ++r) {
    const double* read = reads.data() + r * kReadsPerRay;
    for (int i = 0; i < kRimSamples; ++i) rays[r].samples[i] = sign * read[i];
    rays[r].skin = sign * read[kRimSamples];
  }
  // The crossing of the level halfway from `inner` to `skin` along a ray, or -1.
  const auto crossing = [&](const Ray& ray, double skin) {
    if (inner - skin < kMinRimStep) return -1.0;
    const double level = 0.5 * (inner + skin);
    // The first sample below the level after one at or above it: the comparisons of every pair
    // at once, as bits, rather than a loop whose exit the branch predictor cannot learn.
    unsigned down = 0;
    for (int k = 1; k < kRimSamples; ++k)
      down |= static_cast<unsigned>(ray.samples[k] < level && ray.samples[k - 1] >= level) << k;
    if (down == 0) return -1.0;
    const int i = std::countr_zero(down);
    return ray.t_begin +
           (i - 1 + (ray.samples[i - 1] - level) / (ray.samples[i - 1] - ray.samples[i])) *
               kSampleStepPx;
  };
  // The skin's grey kSkinBeyondRimPx beyond each ray's first crossing (NaN: none), then the
  // crossing again from it.
  std::array<double, kRimRays> skin_beyond;
  std::array<int, kRimRays> beyond_ray;
  int beyond_count = 0;
  for (int r = 0; r < ray_count; ++r) {
    const Ray& ray = rays[r];
    skin_beyond[r] = std::numeric_limits<double>::quiet_NaN();
    const double first = crossing(ray, ray.skin);
    const double x = start.x_px + (first + kSkinBeyondRimPx) * ray.dx;
    const double y = start.y_px + (first + kSkinBeyondRimPx) * ray.dy;
    if (first < 0 || !readable.Inside(x, y)) continue;
    xs[beyond_count] = x;
    ys[beyond_count] = y;
    beyond_ray[beyond_count++] = r;
  }
  BilinearGreysInside(grey, xs.data(), ys.data(), beyond_count, reads.data());
  for (int b = 0; b < beyond_count; ++b) skin_beyond[beyond_ray[b]] = sign * reads[b];
  std::array<RimPoint, kRimRays> points;
  int point_count = 0;
  for (int r = 0; r < ray_count; ++r) {
    if (std::isnan(skin_beyond[r])) continue;
    const double t = crossing(rays[r], skin_beyond[r]);
    if (t < 0) continue;
    points[point_count++] = {t * rays[r].dx, t * rays[r].dy};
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
  // The shift's square against the limit's: std::hypot guards against overflow, at a cost
  // beside the fit's, that a shift of pixels cannot reach.
  if (!EllipseCentre(conic, &cx, &cy) || cx * cx + cy * cy > kMaxRimShiftPx * kMaxRimShiftPx)
    return false;
  *x_px = start.x_px + cx;
  *y_px = start.y_px + cy;
  return true;
}

}  // namespace facecap
