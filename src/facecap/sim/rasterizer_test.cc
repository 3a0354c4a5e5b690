#include "facecap/sim/rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "facecap/sim/test_scene.h"

namespace facecap {
namespace {

// Uniform light: radiance = 100 * albedo everywhere, background 0.
RenderLighting FlatLighting() {
  RenderLighting lighting;
  lighting.white_dn = 100;
  lighting.ambient = 1;
  lighting.background_top_dn = lighting.background_bottom_dn = 0;
  return lighting;
}

// n x n passes on a regular sub-pixel grid: the average is the pixel's area coverage.
cv::Mat RenderSupersampled(Rasterizer& rasterizer, const std::vector<const RenderMesh*>& meshes,
                           const std::vector<RenderDisc>& discs, int n) {
  rasterizer.BeginFrame();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2f jitter((j + 0.5f) / n - 0.5f, (i + 0.5f) / n - 0.5f);
      rasterizer.DrawPass(meshes, discs, FlatLighting(), jitter, 1.0f / (n * n));
    }
  }
  return rasterizer.radiance().clone();
}

TEST(RasterizerTest, SquareCoversItsProjectedArea) {
  Rasterizer rasterizer(MakeTestCamera(0));
  // 100 mm at 1000 mm with f = 600: 60 x 60 px.
  const RenderMesh square = MakeRectangleMesh({3, -2, 1000}, {50, 0, 0}, {0, -50, 0}, 4, 1.0f);
  const cv::Mat image = RenderSupersampled(rasterizer, {&square}, {}, 8);
  EXPECT_NEAR(cv::sum(image)[0] / 100.0, 3600.0, 3600.0 * 0.002);
}

TEST(RasterizerTest, BackFacesAreCulledAndSphereSilhouetteIsRound) {
  Rasterizer rasterizer(MakeTestCamera(0));
  const RenderMesh sphere = MakeSphereMesh({0, 0, 1000}, 80, 48, 1.0f);
  const cv::Mat image = RenderSupersampled(rasterizer, {&sphere}, {}, 4);
  // A sphere of radius R at distance D on the axis projects to a disc of radius
  // f R / sqrt(D^2 - R^2); the tessellated sphere is slightly smaller (polygon inscribed).
  const double radius_px = 600 * 80 / std::sqrt(1000.0 * 1000 - 80 * 80);
  EXPECT_NEAR(cv::sum(image)[0] / 100.0, std::numbers::pi * radius_px * radius_px,
              0.01 * std::numbers::pi * radius_px * radius_px);
  // The far half alone is a bowl seen from inside: all back faces, so nothing is drawn.
  RenderMesh far_half = sphere;
  far_half.triangles.clear();
  for (const Eigen::Vector3i& triangle : sphere.triangles) {
    bool far = true;
    for (int k = 0; k < 3; ++k) far = far && sphere.positions_in_rig[triangle[k]].z() > 1000;
    if (far) far_half.triangles.push_back(triangle);
  }
  ASSERT_GT(far_half.triangles.size(), sphere.triangles.size() / 3);
  EXPECT_EQ(cv::sum(RenderSupersampled(rasterizer, {&far_half}, {}, 1))[0], 0.0);
}

TEST(RasterizerTest, NearerSurfaceWinsWhateverTheDrawingOrder) {
  Rasterizer rasterizer(MakeTestCamera(-0.2));
  const RenderMesh near = MakeRectangleMesh({0, 0, 700}, {40, 0, 0}, {0, -40, 0}, 2, 0.2f);
  const RenderMesh far = MakeRectangleMesh({20, 0, 900}, {60, 0, 0}, {0, -60, 0}, 2, 0.8f);
  for (const auto& order :
       {std::vector<const RenderMesh*>{&near, &far}, std::vector<const RenderMesh*>{&far, &near}}) {
    const cv::Mat image = RenderSupersampled(rasterizer, order, {}, 1);
    EXPECT_NEAR(image.at<float>(120, 160), 20.0f, 1e-3);  // Both cover the centre: near wins.
    EXPECT_NEAR(image.at<float>(120, 200), 80.0f, 1e-3);  // Only the far one reaches here.
  }
}

TEST(RasterizerTest, SlantedDiscIsAnEllipseCentredOnItsProjection) {
  const Camera camera = MakeTestCamera(-0.25);
  Rasterizer rasterizer(camera);
  // A plane turned 60 degrees about the vertical axis, off the image centre where distortion is
  // strong; a 6 mm disc on it.
  const double angle = 60 * std::numbers::pi / 180;
  const Eigen::Vector3f u(static_cast<float>(std::cos(angle)), 0,
                          static_cast<float>(std::sin(angle)));
  const Eigen::Vector3f centre(-150, -90, 600);
  const RenderMesh plane = MakeRectangleMesh(centre, 30 * u, {0, -30, 0}, 6, 0.1f);
  RenderMesh with_disc = plane;
  const Eigen::Vector3f disc_centre = centre + 5 * u;
  // The plane's normal, towards the camera.
  const Eigen::Vector3f disc_normal = u.cross(Eigen::Vector3f(0, -1, 0)).normalized();
  const std::vector<RenderDisc> discs = {{disc_centre, 3.0f, disc_normal, 1.0f}};
  AssignDiscsToTriangles(discs, 0.5f, with_disc);
  const cv::Mat image = RenderSupersampled(rasterizer, {&with_disc}, discs, 8);
  const cv::Mat plain = RenderSupersampled(rasterizer, {&plane}, {}, 8);
  const cv::Mat disc = image - plain;  // The disc's own contribution (90 DN where covered).

  cv::Moments moments = cv::moments(disc);
  const Eigen::Vector2d centroid(moments.m10 / moments.m00, moments.m01 / moments.m00);
  const Eigen::Vector2d expected = *camera.Project(disc_centre.cast<double>());
  // The centroid of a projected disc lies off its centre's projection by perspective alone by
  // ~ r^2 / D^2 of the radius: well under 0.05 px here.
  EXPECT_LT((centroid - expected).norm(), 0.05)
      << centroid.transpose() << " vs " << expected.transpose();
  // Area: the disc seen at 60 degrees is foreshortened to about half.
  const double area_px = moments.m00 / 90.0;
  const double distance = (disc_centre - Eigen::Vector3f::Zero()).norm();
  const Eigen::Vector3f normal = u.cross(Eigen::Vector3f(0, -1, 0)).normalized();
  const double foreshortening = std::abs(normal.dot(disc_centre.normalized()));
  const double expected_area = std::numbers::pi * 9 * foreshortening *
                               std::pow(600 / disc_centre.z(), 2) *
                               std::pow(disc_centre.z() / distance, 2);
  // Distortion at this radius shrinks areas by a few percent: the bound is loose on purpose.
  EXPECT_NEAR(area_px, expected_area, 0.15 * expected_area);
}

// A pixel integrates the light over its area, so a disc's image is centred on the disc's
// projection whatever sub-pixel phase it falls at, even drawn in one pass of point samples (the
// rim's one-pixel ramp, rasterizer.cc): 0.005-0.028 px RMS over 36 phases for 3 and 6 mm discs,
// face on and at 60 deg. With a ramp a quarter of a millimetre wide (under half a pixel), as
// before, the centroid moved by 0.06-0.15 px RMS with the phase, and by up to 0.27 px.
TEST(RasterizerTest, AOnePassDiscIsCentredOnItsProjectionAtEverySubPixelPhase) {
  const Camera camera = MakeTestCamera(0);
  Rasterizer rasterizer(camera);
  constexpr float kDistanceMm = 400;  // 1.5 px per mm at f = 600, as the face takes.
  for (const float tilt_deg : {0.0f, 60.0f}) {
    const float tilt = tilt_deg * std::numbers::pi_v<float> / 180;
    const Eigen::Vector3f normal(0.6f * std::sin(tilt), 0.8f * std::sin(tilt), -std::cos(tilt));
    const Eigen::Vector3f axis_u = normal.cross(Eigen::Vector3f::UnitX()).normalized();
    const Eigen::Vector3f axis_v = normal.cross(axis_u);
    for (const float radius_mm : {1.5f, 3.0f}) {
      double squared_sum = 0, largest = 0;
      int phases = 0;
      for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
          const Eigen::Vector3f centre(i / 9.0f, j / 9.0f, kDistanceMm);  // Phases 1/6 px apart.
          const RenderMesh plane = MakeRectangleMesh(centre, 20 * axis_u, 20 * axis_v, 4, 0.1f);
          RenderMesh with_disc = plane;
          const std::vector<RenderDisc> discs = {{centre, radius_mm, normal, 1.0f}};
          AssignDiscsToTriangles(discs, 0.5f, with_disc);
          const cv::Mat disc = RenderSupersampled(rasterizer, {&with_disc}, discs, 1) -
                               RenderSupersampled(rasterizer, {&plane}, {}, 1);
          const cv::Moments moments = cv::moments(disc);
          const Eigen::Vector2d centroid(moments.m10 / moments.m00, moments.m01 / moments.m00);
          const double error = (centroid - *camera.Project(centre.cast<double>())).norm();
          squared_sum += error * error;
          largest = std::max(largest, error);
          ++phases;
        }
      }
      const double rms = std::sqrt(squared_sum / phases);
      EXPECT_LT(rms, 0.035) << "tilt " << tilt_deg << " deg, radius " << radius_mm << " mm";
      EXPECT_LT(largest, 0.06) << "tilt " << tilt_deg << " deg, radius " << radius_mm << " mm";
    }
  }
}

TEST(RasterizerTest, LargeTriangleEdgesFollowTheLensDistortion) {
  const Camera camera = MakeTestCamera(-0.3);
  Rasterizer rasterizer(camera);
  // One big quad (two triangles) whose left edge is the 3-D line x = -60 at z = 500, reaching
  // from the top to the bottom of the image, where barrel distortion bends it visibly.
  const RenderMesh quad = MakeRectangleMesh({40, 0, 500}, {100, 0, 0}, {0, -150, 0}, 1, 1.0f);
  const cv::Mat image = RenderSupersampled(rasterizer, {&quad}, {}, 4);
  double worst = 0;
  for (int row = 10; row < 230; row += 20) {
    // Where the line crosses this row: bisection on the projected v along the line.
    double low = -150, high = 150;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (low + high);
      (camera.Project(Eigen::Vector3d(-60, mid, 500))->y() < row ? low : high) = mid;
    }
    const double expected_u = camera.Project(Eigen::Vector3d(-60, low, 500))->x();
    // The rendered edge: coverage summed along the row gives the distance from the left
    // image border to the edge, for a quad reaching past the right border.
    double covered = 0;
    for (int x = 0; x < image.cols; ++x) covered += image.at<float>(row, x) / 100.0;
    const double rendered_u = image.cols - 0.5 - covered;
    worst = std::max(worst, std::abs(rendered_u - expected_u));
  }
  // A straight edge between the projected corners would miss by several pixels here.
  EXPECT_LT(worst, 0.15);
}

}  // namespace
}  // namespace facecap
