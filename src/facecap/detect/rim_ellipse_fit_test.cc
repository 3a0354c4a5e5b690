#include "facecap/detect/rim_ellipse_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "facecap/detect/marker_detector.h"

namespace facecap {
namespace {

// An ellipse with its exact centre, drawn by the test itself (not by synthetic_markers.h) over a
// skin image that is not a plane.
struct Ellipse {
  double x = 0, y = 0, a = 3, b = 3, angle = 0;

  // The share of the pixel (px, py) inside, from 16 x 16 sub-samples.
  double Coverage(int px, int py) const {
    constexpr int kSub = 16;
    const double c = std::cos(angle), s = std::sin(angle);
    int inside = 0;
    for (int i = 0; i < kSub; ++i)
      for (int j = 0; j < kSub; ++j) {
        const double dx = px - 0.5 + (j + 0.5) / kSub - x, dy = py - 0.5 + (i + 0.5) / kSub - y;
        const double u = c * dx + s * dy, v = -s * dx + c * dy;
        inside += u * u / (a * a) + v * v / (b * b) <= 1;
      }
    return static_cast<double>(inside) / (kSub * kSub);
  }
};

// The marker of plateau grey `plateau` over `skin` (CV_64F), blurred by sigma 0.7 (defocus),
// with Gaussian noise, as 8-bit grey.
cv::Mat Draw(const cv::Mat& skin, const std::vector<Ellipse>& ellipses, double plateau,
             double noise_sigma, uint32_t seed) {
  cv::Mat radiance = skin.clone();
  for (const Ellipse& e : ellipses)
    for (int y = static_cast<int>(e.y - e.a - 2); y <= e.y + e.a + 2; ++y)
      for (int x = static_cast<int>(e.x - e.a - 2); x <= e.x + e.a + 2; ++x) {
        if (x < 0 || y < 0 || x >= skin.cols || y >= skin.rows) continue;
        const double c = e.Coverage(x, y);
        double& r = radiance.at<double>(y, x);
        r = c * plateau + (1 - c) * r;
      }
  cv::GaussianBlur(radiance, radiance, cv::Size(7, 7), 0.7);
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0, noise_sigma);
  cv::Mat grey(skin.size(), CV_8U);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x)
      grey.at<uint8_t>(y, x) =
          cv::saturate_cast<uint8_t>(radiance.at<double>(y, x) + noise(random));
  return grey;
}

// The second moments of a uniform ellipse: a quarter of its squared semi-axes, rotated.
CentroidMoments MomentsOf(const Ellipse& e, double x, double y) {
  const double c = std::cos(e.angle), s = std::sin(e.angle);
  const double la = e.a * e.a / 4, lb = e.b * e.b / 4;
  return {x, y, c * c * la + s * s * lb, c * s * (la - lb), s * s * la + c * c * lb};
}

TEST(RimEllipseFit, FindsTheCentreOfSlantedDiscsFromAnOffStart) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> unit(0, 1);
  const cv::Mat skin(64, 64, CV_64F, cv::Scalar(90));
  double sum2 = 0;
  constexpr int kDiscs = 60;
  for (int k = 0; k < kDiscs; ++k) {
    Ellipse e;
    e.x = 32 + unit(random);
    e.y = 32 + unit(random);
    e.a = 2.5 + 2 * unit(random);
    e.b = e.a * (0.45 + 0.55 * unit(random));
    e.angle = 3.2 * unit(random);
    const cv::Mat grey = Draw(skin, {e}, 200, 2.0, k);
    // A start 0.4 px off the centre, as a biased weighted centroid would give.
    double x = 0, y = 0;
    ASSERT_TRUE(FitRimEllipseCentre(grey, MomentsOf(e, e.x + 0.3, e.y - 0.25),
                                    MarkerPolarity::kBright, &x, &y))
        << "disc " << k;
    sum2 += std::pow(x - e.x, 2) + std::pow(y - e.y, 2);
  }
  const double rms_px = std::sqrt(sum2 / kDiscs);
  EXPECT_LT(rms_px, 0.04);
  std::cout << "slanted discs, noise 2 grey levels: rim centre RMS " << rms_px << " px\n";
}

// The shape of the skin under a lower-lip marker on the standard take (frame 0, camera 0): the
// lit lip (110) above the marker, the dark line of the mouth 3 px beyond it, the shadow of the
// chin (45) below. The skin beside the marker is far from a plane, and the detector's
// background plane, fitted to the ring around it, is wrong on both sides.
cv::Mat LipSkin(const Ellipse& e) {
  cv::Mat skin(64, 64, CV_64F);
  for (int y = 0; y < skin.rows; ++y)
    for (int x = 0; x < skin.cols; ++x) {
      const double above = e.y - y;  // > 0 above the marker's centre.
      double grey = above > 0 ? 110 : 45;
      if (above > e.b + 3 && above < e.b + 5) grey = 35;  // The mouth.
      if (above >= e.b + 5) grey = 100;                   // The upper lip.
      skin.at<double>(y, x) = grey;
    }
  return skin;
}

TEST(RimEllipseFit, TheDetectorsCentreFollowsTheRimBesideALip) {
  MarkerDetectorOptions with_rim;
  with_rim.rim_fit = true;
  MarkerDetectorOptions without_rim = with_rim;
  without_rim.rim_fit = false;
  MarkerDetector detector_with(with_rim), detector_without(without_rim);
  double mean_dy_with = 0, mean_dy_without = 0, max_error_with = 0;
  constexpr int kMarkers = 20;
  for (int k = 0; k < kMarkers; ++k) {
    Ellipse e;
    e.x = 32 + 0.05 * k;
    e.y = 32 + 0.037 * k;
    e.a = 3.2;
    e.b = 3.0;
    const cv::Mat grey = Draw(LipSkin(e), {e}, 200, 1.5, 100 + k);
    const MarkerDetectionResult a = detector_with.Detect(grey);
    const MarkerDetectionResult b = detector_without.Detect(grey);
    const auto nearest = [&](const MarkerDetectionResult& r) {
      const MarkerDetection* best = nullptr;
      for (const MarkerDetection& d : r.detections)
        if (!best ||
            std::hypot(d.x_px - e.x, d.y_px - e.y) < std::hypot(best->x_px - e.x, best->y_px - e.y))
          best = &d;
      return best;
    };
    const MarkerDetection* da = nearest(a);
    const MarkerDetection* db = nearest(b);
    ASSERT_TRUE(da && db) << "marker " << k << " not found";
    mean_dy_with += (da->y_px - e.y) / kMarkers;
    mean_dy_without += (db->y_px - e.y) / kMarkers;
    max_error_with = std::max(max_error_with, std::hypot(da->x_px - e.x, da->y_px - e.y));
  }
  // Without the rim the centroid is pulled towards the lip by a tenth of a pixel or more.
  EXPECT_GT(std::abs(mean_dy_without), 0.1);
  EXPECT_LT(std::abs(mean_dy_with), 0.03);
  EXPECT_LT(max_error_with, 0.1);
  std::cout << "marker beside a lip: mean y error " << mean_dy_with << " px with the rim, "
            << mean_dy_without << " px with the weighted centroid alone\n";
}

TEST(RimEllipseFit, GivesUpAndLeavesTheCentreWhereTheRimIsNotSeen) {
  const cv::Mat skin(64, 64, CV_64F, cv::Scalar(90));
  Ellipse e;
  e.x = 32.3;
  e.y = 31.8;
  double x = -1, y = -1;
  // Degenerate moments: no ellipse to search along.
  EXPECT_FALSE(FitRimEllipseCentre(Draw(skin, {e}, 200, 0, 1), {e.x, e.y, 1, 1, 1},
                                   MarkerPolarity::kBright, &x, &y));
  // A dark marker searched for as a bright one: the grey rises across its rim.
  EXPECT_FALSE(FitRimEllipseCentre(Draw(skin, {e}, 20, 0, 1), MomentsOf(e, e.x, e.y),
                                   MarkerPolarity::kBright, &x, &y));
  // In a corner of the image, a quarter of it seen: most rays leave the image.
  e.x = 0.4;
  e.y = 0.3;
  EXPECT_FALSE(FitRimEllipseCentre(Draw(skin, {e}, 200, 0, 1), MomentsOf(e, 1.2, 1.1),
                                   MarkerPolarity::kBright, &x, &y));
  EXPECT_EQ(x, -1);
  EXPECT_EQ(y, -1);
  // Cut by one border with two thirds of the rim seen: the rim still gives the whole disc's centre
  // to a tenth of a pixel (the centroid of the part seen lies 0.6 px off).
  e.x = 1.2;
  e.y = 31.8;
  EXPECT_TRUE(FitRimEllipseCentre(Draw(skin, {e}, 200, 0, 1), MomentsOf(e, 1.8, e.y),
                                  MarkerPolarity::kBright, &x, &y));
  EXPECT_NEAR(x, e.x, 0.1);
  EXPECT_NEAR(y, e.y, 0.05);
  // The same dark marker with dark polarity is found.
  e.x = 32.3;
  EXPECT_TRUE(FitRimEllipseCentre(Draw(skin, {e}, 20, 0, 1), MomentsOf(e, e.x, e.y),
                                  MarkerPolarity::kDark, &x, &y));
  EXPECT_NEAR(x, e.x, 0.03);
  EXPECT_NEAR(y, e.y, 0.03);
}

}  // namespace
}  // namespace facecap
