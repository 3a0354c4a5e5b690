#include "facecap/detect/marker_detector.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "facecap/detect/reference_marker_detector.h"
#include "facecap/detect/synthetic_markers.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// The detection nearest to each truth marker within `tolerance_px`, or -1.
std::vector<int> MatchToTruth(const std::vector<SyntheticMarker>& truth,
                              const std::vector<MarkerDetection>& detections,
                              double tolerance_px = 2.0) {
  std::vector<int> match(truth.size(), -1);
  for (size_t t = 0; t < truth.size(); ++t) {
    double best = tolerance_px;
    for (size_t d = 0; d < detections.size(); ++d) {
      const double e =
          std::hypot(detections[d].x_px - truth[t].x_px, detections[d].y_px - truth[t].y_px);
      if (e < best) {
        best = e;
        match[t] = static_cast<int>(d);
      }
    }
  }
  return match;
}

struct Accuracy {
  int found = 0;
  double rms_px = 0;
  double mean_dx_px = 0, mean_dy_px = 0;  // The bias: the mean signed error.
};

Accuracy Measure(const std::vector<SyntheticMarker>& truth,
                 const std::vector<MarkerDetection>& detections) {
  const std::vector<int> match = MatchToTruth(truth, detections);
  Accuracy accuracy;
  double sum2 = 0;
  for (size_t t = 0; t < truth.size(); ++t) {
    if (match[t] < 0) continue;
    ++accuracy.found;
    const MarkerDetection& d = detections[match[t]];
    sum2 += std::pow(d.x_px - truth[t].x_px, 2) + std::pow(d.y_px - truth[t].y_px, 2);
    accuracy.mean_dx_px += d.x_px - truth[t].x_px;
    accuracy.mean_dy_px += d.y_px - truth[t].y_px;
  }
  if (accuracy.found > 0) {
    accuracy.rms_px = std::sqrt(sum2 / accuracy.found);
    accuracy.mean_dx_px /= accuracy.found;
    accuracy.mean_dy_px /= accuracy.found;
  }
  return accuracy;
}

void ExpectSameDetections(const std::vector<MarkerDetection>& expected,
                          const std::vector<MarkerDetection>& actual, double tolerance,
                          const std::string& what) {
  ASSERT_EQ(expected.size(), actual.size()) << what;
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(expected[i].x_px, actual[i].x_px, tolerance) << what << " detection " << i;
    EXPECT_NEAR(expected[i].y_px, actual[i].y_px, tolerance) << what << " detection " << i;
    EXPECT_EQ(expected[i].area_px, actual[i].area_px) << what << " detection " << i;
    // Roundness is the square root of the axes' variance ratio, which near 0 (a region whose
    // weight lies on a line) turns the eigen solvers' rounding of 1e-16 into 1e-8: the ratio
    // itself is compared.
    EXPECT_NEAR(expected[i].roundness * expected[i].roundness,
                actual[i].roundness * actual[i].roundness, tolerance)
        << what << " " << i;
    EXPECT_NEAR(expected[i].contrast, actual[i].contrast, 1e-6) << what << " " << i;
    EXPECT_EQ(expected[i].touches_image_border, actual[i].touches_image_border) << what;
  }
}

// 60 discs of 9 px diameter (6 mm at the standard take's scale) on a shaded, vignetted, noisy
// background: the clear case.
struct Scene {
  SyntheticImageOptions options;
  std::vector<SyntheticMarker> markers;
  cv::Mat image;
};

Scene ClearDiscs(uint32_t seed, double ellipse_fraction = 0.0, int width = 640, int height = 480) {
  Scene scene;
  scene.options.width = width;
  scene.options.height = height;
  scene.options.seed = seed;
  scene.markers =
      ScatterSyntheticMarkers(60, width, height, 4.5, 22.0, 10.0, ellipse_fraction, seed);
  scene.image = RenderSyntheticMarkers(scene.options, scene.markers);
  return scene;
}

// The issue's bound on the standard take, 0.08 px. The centroid's weights grow over the band
// from 60% to 90% of a pixel's coverage by the disc only (marker_detector.h), which on a face
// keeps the lit skin beside a marker out; on these sharp-edged discs it costs the centroid the
// rim's finest sub-pixel information: about 0.05 px where weights from 0 reached 0.02-0.04.
constexpr double kCentroidRmsBoundPx = 0.08;

TEST(MarkerDetector, FindsEveryClearDiscWithCentroidErrorUnderTheIssuesBound) {
  MarkerDetector detector;
  double sum2 = 0;
  int found = 0, total = 0;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const Scene scene = ClearDiscs(seed);
    ASSERT_EQ(scene.markers.size(), 60u);
    const MarkerDetectionResult result = detector.Detect(scene.image);
    const Accuracy accuracy = Measure(scene.markers, result.detections);
    EXPECT_EQ(accuracy.found, 60) << "seed " << seed;
    EXPECT_EQ(result.detections.size(), 60u) << "no false detections, seed " << seed;
    sum2 += accuracy.rms_px * accuracy.rms_px * accuracy.found;
    found += accuracy.found;
    total += 60;
  }
  const double rms = std::sqrt(sum2 / found);
  EXPECT_EQ(found, total);
  EXPECT_LT(rms, kCentroidRmsBoundPx) << "centroid RMS error " << rms << " px";
  std::cout << "clear discs, noise sigma 2: recall " << found << "/" << total << ", centroid RMS "
            << rms << " px\n";
}

TEST(MarkerDetector, CentroidIsUnbiasedWithoutNoise) {
  Scene scene = ClearDiscs(7);
  scene.options.noise_sigma = 0;
  scene.image = RenderSyntheticMarkers(scene.options, scene.markers);
  const MarkerDetectionResult result = MarkerDetector().Detect(scene.image);
  const Accuracy accuracy = Measure(scene.markers, result.detections);
  EXPECT_EQ(accuracy.found, 60);
  // Each disc's error is its rim's sampling on the pixel grid, of either sign: no common shift
  // beyond a few standard errors of the mean of 60 discs (0.05 / sqrt(60) ~ 0.007 px).
  EXPECT_LT(std::abs(accuracy.mean_dx_px), 0.025);
  EXPECT_LT(std::abs(accuracy.mean_dy_px), 0.025);
  EXPECT_LT(accuracy.rms_px, kCentroidRmsBoundPx);
  std::cout << "clear discs without noise: centroid RMS " << accuracy.rms_px << " px, mean error ("
            << accuracy.mean_dx_px << ", " << accuracy.mean_dy_px << ") px\n";
}

TEST(MarkerDetector, SlantedDiscsAreFoundWithTheirAxisRatioAsRoundness) {
  const Scene scene = ClearDiscs(11, /*ellipse_fraction=*/1.0);
  const MarkerDetectionResult result = MarkerDetector().Detect(scene.image);
  const std::vector<int> match = MatchToTruth(scene.markers, result.detections);
  const Accuracy accuracy = Measure(scene.markers, result.detections);
  EXPECT_EQ(accuracy.found, static_cast<int>(scene.markers.size()));
  EXPECT_LT(accuracy.rms_px, kCentroidRmsBoundPx);
  for (size_t t = 0; t < scene.markers.size(); ++t) {
    if (match[t] < 0) continue;
    // Blur and the region's pixel grid make thin ellipses look a little rounder.
    EXPECT_NEAR(result.detections[match[t]].roundness, scene.markers[t].aspect, 0.12)
        << "marker " << t;
  }
}

TEST(MarkerDetector, RoundDiscsHaveRoundnessNearOne) {
  const Scene scene = ClearDiscs(3);
  for (const MarkerDetection& d : MarkerDetector().Detect(scene.image).detections)
    EXPECT_GT(d.roundness, 0.9);
}

TEST(MarkerDetector, DarkMarkersNeedDarkPolarity) {
  Scene scene = ClearDiscs(5);
  scene.options.background_grey = 170;
  for (SyntheticMarker& marker : scene.markers) marker.contrast = -90;
  scene.image = RenderSyntheticMarkers(scene.options, scene.markers);

  MarkerDetectorOptions dark;
  dark.polarity = MarkerPolarity::kDark;
  const MarkerDetectionResult found = MarkerDetector(dark).Detect(scene.image);
  const Accuracy accuracy = Measure(scene.markers, found.detections);
  EXPECT_EQ(accuracy.found, 60);
  EXPECT_EQ(found.detections.size(), 60u);
  EXPECT_LT(accuracy.rms_px, kCentroidRmsBoundPx);

  EXPECT_TRUE(MarkerDetector().Detect(scene.image).detections.empty())
      << "bright polarity must reject dark discs at the grey-level check";
  dark.max_centre_grey = 40;  // The paper's absolute check: these centres are ~80-100.
  EXPECT_TRUE(MarkerDetector(dark).Detect(scene.image).detections.empty());
}

TEST(MarkerDetector, AbsoluteCentreGreyCheckRejectsDimMarkers) {
  Scene scene = ClearDiscs(6);
  for (size_t i = 0; i < scene.markers.size(); ++i) scene.markers[i].contrast = i % 2 ? 40 : 120;
  scene.image = RenderSyntheticMarkers(scene.options, scene.markers);
  MarkerDetectorOptions options;
  options.min_centre_grey = 170;  // Background ~100 (less in the corners): bright ones pass.
  const MarkerDetectionResult result = MarkerDetector(options).Detect(scene.image);
  const std::vector<int> match = MatchToTruth(scene.markers, result.detections);
  for (size_t i = 0; i < scene.markers.size(); ++i)
    EXPECT_EQ(match[i] >= 0, i % 2 == 0) << "marker " << i;
}

TEST(MarkerDetector, AreaBoundsRejectTooSmallAndTooLargeBlobs) {
  SyntheticImageOptions image_options;
  std::vector<SyntheticMarker> markers;
  std::vector<int> kind;  // 0 small, 1 right, 2 large.
  for (int i = 0; i < 15; ++i) {
    const double x = 40 + 40 * i, radius[3] = {1.5, 4.5, 14.0};
    for (int k = 0; k < 3; ++k) {
      SyntheticMarker marker;
      marker.x_px = x + 0.3 * k;
      marker.y_px = 80 + 150 * k + 0.17 * i;
      marker.radius_px = radius[k];
      markers.push_back(marker);
      kind.push_back(k);
    }
  }
  const cv::Mat image = RenderSyntheticMarkers(image_options, markers);
  MarkerDetectorOptions options;
  const MarkerDetectionResult all = MarkerDetector(options).Detect(image);
  // With loose bounds the three sizes are found; their areas order them.
  options.min_area_px = 1;
  options.max_area_px = 1500;
  const MarkerDetectionResult loose = MarkerDetector(options).Detect(image);
  const std::vector<int> loose_match = MatchToTruth(markers, loose.detections);
  int small_max = 0, right_min = 1 << 20, right_max = 0, large_min = 1 << 20;
  for (size_t i = 0; i < markers.size(); ++i) {
    ASSERT_GE(loose_match[i], 0) << "marker " << i << " kind " << kind[i];
    const int area = loose.detections[loose_match[i]].area_px;
    if (kind[i] == 0) small_max = std::max(small_max, area);
    if (kind[i] == 1) right_min = std::min(right_min, area), right_max = std::max(right_max, area);
    if (kind[i] == 2) large_min = std::min(large_min, area);
  }
  ASSERT_LT(small_max, right_min);
  ASSERT_LT(right_max, large_min);
  options.min_area_px = (small_max + right_min) / 2;
  options.max_area_px = (right_max + large_min) / 2;
  const MarkerDetectionResult bounded = MarkerDetector(options).Detect(image);
  const std::vector<int> match = MatchToTruth(markers, bounded.detections);
  for (size_t i = 0; i < markers.size(); ++i)
    EXPECT_EQ(match[i] >= 0, kind[i] == 1) << "marker " << i << " kind " << kind[i];
  EXPECT_EQ(bounded.detections.size(), 15u);
  EXPECT_GE(all.detections.size(), 15u);
}

TEST(MarkerDetector, PartlyCutDiscsAreFoundAndFlaggedAtTheImageBorder) {
  SyntheticImageOptions image_options;
  std::vector<SyntheticMarker> markers;
  for (int i = 0; i < 8; ++i) {
    SyntheticMarker marker;
    marker.x_px = 100 + 60 * i + 0.37;
    marker.y_px = 240.2;
    markers.push_back(marker);
  }
  // Cut by the image edges: the left and top edges.
  markers.push_back({1.5, 100.3, 4.5, 1.0, 0, 100});
  markers.push_back({300.6, 0.8, 4.5, 1.0, 0, 100});
  // Half of markers 1 and 5 hidden by dark occluders (from their centre line rightwards).
  image_options.occluders.push_back({markers[1].x_px + 0.5, 200, 30, 80});
  image_options.occluders.push_back({markers[5].x_px + 0.5, 200, 30, 80});
  const cv::Mat image = RenderSyntheticMarkers(image_options, markers);
  const MarkerDetectionResult result = MarkerDetector().Detect(image);
  const std::vector<int> match = MatchToTruth(markers, result.detections, 3.0);
  for (size_t i = 0; i < markers.size(); ++i) {
    if (i == 1 || i == 5) {
      // Merged with the occluder's strong edge the region is no longer round: it is either
      // dropped or reported on the part seen, never on the hidden side.
      if (match[i] >= 0) {
        EXPECT_LT(result.detections[match[i]].x_px, markers[i].x_px);
      }
      continue;
    }
    ASSERT_GE(match[i], 0) << "marker " << i;
    const MarkerDetection& d = result.detections[match[i]];
    EXPECT_EQ(d.touches_image_border, i >= 8) << "marker " << i;
    // One disc each, noise and all: the per-disc error, a little above the RMS bound.
    if (i < 8) {
      EXPECT_LT(std::hypot(d.x_px - markers[i].x_px, d.y_px - markers[i].y_px), 0.1);
    }
  }
  for (const MarkerDetection& d : result.detections)
    EXPECT_FALSE(d.x_px > markers[1].x_px + 1 && d.x_px < markers[1].x_px + 30 &&
                 std::abs(d.y_px - 240) < 40)
        << "nothing reported inside the occluder";
}

// The fast detector against the slow, clear one: the same detections on many images and options.
TEST(MarkerDetector, FastPathEqualsReferenceImplementation) {
  int compared = 0;
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    Scene scene;
    scene.options.width = 200 + 13 * seed;
    scene.options.height = 150 + 7 * seed;
    scene.options.seed = seed;
    scene.options.noise_sigma = 1.0 + seed % 4;
    scene.options.blur_sigma = 0.3 * (seed % 3);
    scene.markers = ScatterSyntheticMarkers(25, scene.options.width, scene.options.height,
                                            2.5 + seed % 5, 9.0 + seed % 4, -3.0, 0.4, seed);
    for (size_t i = 0; i < scene.markers.size(); ++i)
      if (i % 5 == 4) scene.markers[i].contrast = -70;
    scene.image = RenderSyntheticMarkers(scene.options, scene.markers);
    MarkerDetectorOptions options;
    options.polarity = seed % 2 ? MarkerPolarity::kBright : MarkerPolarity::kDark;
    options.close_gaps = seed % 3 != 0;
    options.threshold_mode =
        seed % 4 == 0 ? GradientThresholdMode::kAutomatic : GradientThresholdMode::kFixed;
    options.gradient_threshold = 40 + 8 * (seed % 5);
    options.centroid_grow_px = seed % 3;
    options.background_ring_px = 1 + seed % 3;
    options.min_roundness = 0.1 * (seed % 4);
    options.min_contrast = 4 + seed % 9;
    MarkerDetector detector(options);
    const MarkerDetectionResult fast = detector.Detect(scene.image);
    const std::vector<MarkerDetection> reference = ReferenceDetectMarkers(scene.image, options);
    ExpectSameDetections(reference, fast.detections, 1e-9, "seed " + std::to_string(seed));
    compared += static_cast<int>(reference.size());
  }
  EXPECT_GT(compared, 100);
}

// The stress take's optics: defocus of 1 px, noise of 5 grey levels, markers 60 above the skin.
// Noise breaks the marker-side half of many rings; the whole ring still encloses the interior
// (FillEnclosedByEitherSide), and the fast path still equals the reference.
TEST(MarkerDetector, NoisyBlurredDiscsAreFoundWholeNotAsArcsOfTheirRings) {
  int markers = 0, found_once = 0, split = 0;
  double sum2 = 0;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    Scene scene;
    scene.options.seed = seed;
    scene.options.blur_sigma = 1.0;
    scene.options.noise_sigma = 5.0;
    scene.markers = ScatterSyntheticMarkers(60, 640, 480, 4.0, 22.0, 10.0, 0.3, seed);
    for (SyntheticMarker& marker : scene.markers) marker.contrast = 60;
    scene.image = RenderSyntheticMarkers(scene.options, scene.markers);
    MarkerDetector detector;
    const MarkerDetectionResult result = detector.Detect(scene.image);
    for (const SyntheticMarker& marker : scene.markers) {
      ++markers;
      int near = 0;
      double best = 1e9;
      for (const MarkerDetection& d : result.detections) {
        const double e = std::hypot(d.x_px - marker.x_px, d.y_px - marker.y_px);
        if (e < 2 * marker.radius_px) ++near;
        best = std::min(best, e);
      }
      split += near > 1 ? 1 : 0;
      if (near == 1) {
        ++found_once;
        sum2 += best * best;
      }
    }
    ExpectSameDetections(ReferenceDetectMarkers(scene.image, detector.options()), result.detections,
                         1e-9, "seed " + std::to_string(seed));
  }
  const double rms = std::sqrt(sum2 / found_once);
  std::cout << "noisy blurred discs: " << found_once << "/" << markers << " found once, " << split
            << " split, centroid RMS " << rms << " px\n";
  // Marker-side rings alone: 74 of the 240 split, 164 found once, 0.53 px.
  EXPECT_LE(split, markers / 10);
  EXPECT_GE(found_once, markers * 9 / 10);
  EXPECT_LT(rms, 0.35);
}

// Markers that one region holds (marker_cores.h): pairs in which one disc lies partly behind
// the other (as near the lips, seen from the side), its rim a seam of skin grey. Unsplit, each
// pair is one region measured between its markers; split, each marker is found on its core, the
// fast path still equals the reference, and window mode the full frame.
TEST(MarkerDetector, MarkersSharingARegionAreMeasuredEachOnItsCore) {
  constexpr int kShift = 4, kScale = 1 << kShift;  // cv::circle's sub-pixel centres.
  cv::Mat image(120, 200, CV_8UC1, cv::Scalar(100));
  std::vector<SyntheticMarker> behind, front;
  for (const auto& [x, y, radius] : std::vector<std::array<double, 3>>{
           {40.3, 30.6, 4.5}, {120.7, 40.2, 5.0}, {60.4, 85.5, 4.0}}) {
    SyntheticMarker back_marker{x, y, radius}, front_marker{x + 1.9 * radius, y + 0.4, radius};
    const auto centre = [&](const SyntheticMarker& m) {
      return cv::Point(static_cast<int>(std::lround(m.x_px * kScale)),
                       static_cast<int>(std::lround(m.y_px * kScale)));
    };
    const int r = static_cast<int>(std::lround(radius * kScale));
    cv::circle(image, centre(back_marker), r, cv::Scalar(200), cv::FILLED, cv::LINE_AA, kShift);
    cv::circle(image, centre(front_marker), r + kScale, cv::Scalar(120), cv::FILLED, cv::LINE_AA,
               kShift);
    cv::circle(image, centre(front_marker), r, cv::Scalar(200), cv::FILLED, cv::LINE_AA, kShift);
    behind.push_back(back_marker);
    front.push_back(front_marker);
  }
  cv::GaussianBlur(image, image, cv::Size(5, 5), 0.7);

  // The paper's plain threshold (edges of either side): the rings of the two discs fuse.
  MarkerDetectorOptions options;
  options.marker_side_edges = false;
  MarkerDetectorOptions unsplit = options;
  unsplit.split_min_depth = 0;
  const std::vector<MarkerDetection> unsplit_detections =
      MarkerDetector(unsplit).Detect(image).detections;
  const std::vector<int> unsplit_front = MatchToTruth(front, unsplit_detections, 1.0);
  EXPECT_EQ(std::count(unsplit_front.begin(), unsplit_front.end(), -1), 3);

  MarkerDetector detector(options);
  const MarkerDetectionResult result = detector.Detect(image);
  EXPECT_EQ(result.detections.size(), 6u);
  const std::vector<int> front_match = MatchToTruth(front, result.detections, 1.0);
  const std::vector<int> behind_match = MatchToTruth(behind, result.detections, 2.0);
  for (size_t m = 0; m < front.size(); ++m) {
    ASSERT_GE(front_match[m], 0) << "pair " << m;
    ASSERT_GE(behind_match[m], 0) << "pair " << m;
    const MarkerDetection& d = result.detections[front_match[m]];
    EXPECT_LT(std::hypot(d.x_px - front[m].x_px, d.y_px - front[m].y_px), 0.3) << "pair " << m;
  }
  ExpectSameDetections(ReferenceDetectMarkers(image, detector.options()), result.detections, 1e-9,
                       "markers sharing a region");
  std::vector<SearchWindow> windows;
  for (const SyntheticMarker& marker : front) windows.push_back({marker.x_px, marker.y_px, 12});
  ExpectSameDetections(result.detections, detector.DetectInWindows(image, windows).detections, 1e-9,
                       "window mode");
}

TEST(MarkerDetector, FastPathEqualsReferenceOnNoise) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 4; ++trial) {
    cv::Mat noise(90 + trial * 11, 120 + trial * 7, CV_8UC1);
    cv::randn(noise, 100, 8 + 2 * trial);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 0.6 + 0.1 * trial);
    MarkerDetectorOptions options;
    options.min_area_px = 2;
    options.min_contrast = 0;
    options.min_roundness = 0;
    options.gradient_threshold = 40 + 8 * trial;
    options.marker_side_edges = trial % 2 == 0;
    options.close_gaps = trial >= 2;
    const MarkerDetectionResult fast = MarkerDetector(options).Detect(noise);
    ExpectSameDetections(ReferenceDetectMarkers(noise, options), fast.detections, 1e-9,
                         "noise trial " + std::to_string(trial));
    EXPECT_GT(fast.components, 20);
  }
}

// Window mode holds exactly the full-frame detections whose centroid lies inside a window.
TEST(MarkerDetector, WindowModeEqualsFullFrameInsideTheWindows) {
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    // Dense markers, so that windows meet neighbours cut by their borders.
    Scene scene;
    scene.options.seed = seed;
    scene.markers = ScatterSyntheticMarkers(150, 640, 480, 3.0 + seed % 3, 13.0, -2.0, 0.3, seed);
    scene.image = RenderSyntheticMarkers(scene.options, scene.markers);
    MarkerDetector detector;
    const MarkerDetectionResult full = detector.Detect(scene.image);

    std::mt19937 rng(seed);
    std::normal_distribution<double> offset(0.0, 4.0);
    std::uniform_real_distribution<double> radius(4.0, 20.0), anywhere_x(-20, 660),
        anywhere_y(-20, 500);
    std::vector<SearchWindow> windows;
    for (size_t i = 0; i < scene.markers.size(); i += 2)
      windows.push_back(
          {scene.markers[i].x_px + offset(rng), scene.markers[i].y_px + offset(rng), radius(rng)});
    for (int i = 0; i < 30; ++i) windows.push_back({anywhere_x(rng), anywhere_y(rng), radius(rng)});
    windows.push_back({windows[0].x_px + 3, windows[0].y_px, 12});  // Overlapping windows[0].

    // The windows' rects, and the whole image (where they would cover much of it).
    for (const double full_frame_share : {1e9, 0.0}) {
      MarkerDetectorOptions options;
      options.window_full_frame_share = full_frame_share;
      MarkerDetector windowed_detector(options);
      const MarkerDetectionResult windowed =
          windowed_detector.DetectInWindows(scene.image, windows);
      if (full_frame_share == 0.0) {
        // The whole image labelled, and only the regions that reach a window measured.
        EXPECT_EQ(windowed.components, full.components) << "whole";
        EXPECT_LT(windowed.candidates, full.candidates) << "whole";
      }
      ASSERT_EQ(windowed.window_detections.size(), windows.size());
      std::vector<MarkerDetection> expected;
      for (const MarkerDetection& d : full.detections) {
        const bool inside = std::any_of(windows.begin(), windows.end(), [&](const SearchWindow& w) {
          return std::pow(d.x_px - w.x_px, 2) + std::pow(d.y_px - w.y_px, 2) <=
                 w.radius_px * w.radius_px;
        });
        if (inside) expected.push_back(d);
      }
      ExpectSameDetections(expected, windowed.detections, 0.0, "seed " + std::to_string(seed));
      int empty_windows = 0;
      for (size_t w = 0; w < windows.size(); ++w) {
        std::vector<int> listed = windowed.window_detections[w];
        for (size_t k = 1; k < listed.size(); ++k) {
          const auto distance = [&](int d) {
            return std::hypot(windowed.detections[d].x_px - windows[w].x_px,
                              windowed.detections[d].y_px - windows[w].y_px);
          };
          EXPECT_LE(distance(listed[k - 1]), distance(listed[k])) << "nearest first";
        }
        std::sort(listed.begin(), listed.end());
        std::vector<int> inside;
        for (size_t d = 0; d < windowed.detections.size(); ++d) {
          if (std::hypot(windowed.detections[d].x_px - windows[w].x_px,
                         windowed.detections[d].y_px - windows[w].y_px) <= windows[w].radius_px)
            inside.push_back(static_cast<int>(d));
        }
        EXPECT_EQ(listed, inside) << "window " << w;
        if (listed.empty()) ++empty_windows;
      }
      EXPECT_GT(empty_windows, 0) << "some random windows hold no marker";
      EXPECT_FALSE(windowed.window_detections[0].empty());
      // Markers seen by both overlapping windows appear once in the detections.
      for (size_t a = 0; a < windowed.detections.size(); ++a)
        for (size_t b = a + 1; b < windowed.detections.size(); ++b)
          EXPECT_GT(std::hypot(windowed.detections[a].x_px - windowed.detections[b].x_px,
                               windowed.detections[a].y_px - windowed.detections[b].y_px),
                    1.0);
    }
  }
}

TEST(MarkerDetector, WindowModeWithAutomaticThresholdFindsTheMarkers) {
  const Scene scene = ClearDiscs(21);
  MarkerDetectorOptions options;
  options.threshold_mode = GradientThresholdMode::kAutomatic;
  MarkerDetector detector(options);
  std::vector<SearchWindow> windows;
  for (const SyntheticMarker& marker : scene.markers)
    windows.push_back({marker.x_px + 1.5, marker.y_px - 1.0, 12});
  const MarkerDetectionResult result = detector.DetectInWindows(scene.image, windows);
  EXPECT_EQ(Measure(scene.markers, result.detections).found, 60);
  for (const auto& list : result.window_detections) EXPECT_EQ(list.size(), 1u);
  EXPECT_EQ(Measure(scene.markers, detector.Detect(scene.image).detections).found, 60);
}

// A window measures only the regions that can hold a detection inside its disc: those whose box,
// grown by centroid_grow_px and the rim fit's largest shift (1 px), reaches the disc. A marker cut
// by the corner of the window's square is neither followed beyond the square nor measured; one
// across the disc's rim is measured and, its centroid outside, not listed.
TEST(MarkerDetector, WindowModeMeasuresOnlyTheRegionsThatCanReachTheDisc) {
  SyntheticImageOptions image_options;
  image_options.width = 200;
  image_options.height = 160;
  const std::vector<SyntheticMarker> markers = {{100, 80}, {114.5, 65.5}, {100, 95}};
  const cv::Mat image = RenderSyntheticMarkers(image_options, markers);
  MarkerDetectorOptions options;
  options.centroid_grow_px = 0;  // The window's square grown by 1 px is examined first.
  MarkerDetector detector(options);
  ASSERT_EQ(detector.Detect(image).detections.size(), 3u);
  // Radius 12 at (100, 80), square [87, 113]: a corner of marker 1 shows in its corner, its box
  // grown by 1 px still beyond the disc; marker 2's region starts 10.5 px below the centre.
  const MarkerDetectionResult result = detector.DetectInWindows(image, {{100, 80, 12}});
  EXPECT_EQ(result.candidates, 2);
  ASSERT_EQ(result.detections.size(), 1u);
  EXPECT_NEAR(result.detections[0].x_px, 100, 0.05);
  EXPECT_NEAR(result.detections[0].y_px, 80, 0.05);
  EXPECT_EQ(result.window_detections[0], std::vector<int>{0});
}

TEST(MarkerDetector, BadWindowsAreRejectedNamingTheWindow) {
  const Scene scene = ClearDiscs(2);
  MarkerDetector detector;
  try {
    detector.DetectInWindows(scene.image, {{10, 10, 5}, {20, 20, 0}});
    FAIL() << "radius 0 accepted";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(error.what()).find("search window 1"), std::string::npos) << error.what();
  }
  EXPECT_THROW(detector.DetectInWindows(scene.image, {{NAN, 10, 5}}), Error);
  EXPECT_TRUE(detector.DetectInWindows(scene.image, {}).detections.empty());
}

TEST(MarkerDetector, EmptyImageIsBadInput) {
  MarkerDetector detector;
  try {
    detector.Detect(cv::Mat());
    FAIL() << "empty image accepted";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(error.what()).find("empty"), std::string::npos) << error.what();
  }
  EXPECT_THROW(detector.Detect(cv::Mat(10, 10, CV_32FC1, cv::Scalar(0))), Error);
  EXPECT_THROW(detector.DetectInWindows(cv::Mat(), {{1, 1, 1}}), Error);
}

TEST(MarkerDetector, ColourImageIsConvertedAndSaid) {
  const Scene scene = ClearDiscs(4);
  cv::Mat colour;
  cv::cvtColor(scene.image, colour, cv::COLOR_GRAY2BGR);
  MarkerDetector detector;
  const MarkerDetectionResult grey = detector.Detect(scene.image);
  const MarkerDetectionResult converted = detector.Detect(colour);
  EXPECT_FALSE(grey.converted_from_colour);
  EXPECT_TRUE(converted.converted_from_colour);
  ASSERT_EQ(converted.warnings.size(), 1u);
  EXPECT_NE(converted.warnings[0].find("3 channels"), std::string::npos);
  ExpectSameDetections(grey.detections, converted.detections, 0.0, "colour");
  cv::Mat bgra;
  cv::cvtColor(scene.image, bgra, cv::COLOR_GRAY2BGRA);
  EXPECT_TRUE(detector.Detect(bgra).converted_from_colour);
}

TEST(MarkerDetector, UniformImagesHoldNoMarkers) {
  MarkerDetector detector;
  for (int grey : {0, 255, 128}) {
    const cv::Mat image(480, 640, CV_8UC1, cv::Scalar(grey));
    const MarkerDetectionResult result = detector.Detect(image);
    EXPECT_TRUE(result.detections.empty()) << "grey " << grey;
    EXPECT_EQ(result.components, 0) << "grey " << grey;
    EXPECT_TRUE(detector.DetectInWindows(image, {{320, 240, 12}}).window_detections[0].empty());
  }
  // Tiny images: no room for a gradient, nothing found, nothing thrown.
  EXPECT_TRUE(detector.Detect(cv::Mat(1, 1, CV_8UC1, cv::Scalar(9))).detections.empty());
  EXPECT_TRUE(detector.Detect(cv::Mat(2, 5, CV_8UC1, cv::Scalar(9))).detections.empty());
}

TEST(MarkerDetector, PureNoiseIsBoundedByTheCandidateCapAndReported) {
  // Gaussian noise of sigma 12 lightly blurred: thousands of small regions above the threshold.
  cv::Mat noise(480, 640, CV_8UC1);
  cv::randn(noise, 100, 12);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 0.7);
  MarkerDetectorOptions options;
  options.min_area_px = 1;
  options.max_candidates = 500;
  MarkerDetector detector(options);
  const MarkerDetectionResult result = detector.Detect(noise);
  EXPECT_GT(result.components, 1000) << "noise makes thousands of regions";
  EXPECT_EQ(result.candidates, 500);
  EXPECT_TRUE(result.candidates_capped);
  ASSERT_FALSE(result.warnings.empty());
  EXPECT_NE(result.warnings.back().find("max_candidates"), std::string::npos);
  EXPECT_LE(result.detections.size(), 500u);
  // The default checks (contrast, roundness) keep few of them.
  const MarkerDetectionResult defaults = MarkerDetector().Detect(noise);
  EXPECT_LT(defaults.detections.size(), 0.05 * defaults.components);
}

TEST(MarkerDetector, OptionsCheckNamesTheField) {
  MarkerDetectorOptions options;
  options.max_area_px = 5;
  options.min_area_px = 10;
  try {
    options.Check();
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("max_area_px"), std::string::npos) << error.what();
  }
  options = {};
  options.min_roundness = 1.5;
  EXPECT_THROW(MarkerDetector{options}, Error);
  options = {};
  options.gradient_threshold = 0;
  EXPECT_THROW(options.Check(), Error);
  EXPECT_NO_THROW(MarkerDetectorOptions().Check());
}

TEST(MarkerDetector, RepeatedCallsGiveIdenticalResults) {
  const Scene a = ClearDiscs(8), b = ClearDiscs(9, 0.5, 320, 240);
  MarkerDetector detector;
  const MarkerDetectionResult first = detector.Detect(a.image);
  detector.Detect(b.image);  // Another size in between: the scratch memory is reused.
  ExpectSameDetections(first.detections, detector.Detect(a.image).detections, 0.0, "repeat");
}

}  // namespace
}  // namespace facecap
