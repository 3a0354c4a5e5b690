#include "facecap/sim/marker_visibility.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "facecap/sim/test_scene.h"

namespace facecap {
namespace {

constexpr float kDistanceMm = 200;  // 3 px per mm with MakeTestCamera.
constexpr float kRadiusMm = 3;      // 9 px.
const Eigen::Vector3f kTowardsCamera(0, 0, -1);

// Skin facing the camera: the rectangle around `centre` reaching half_width and half_height mm.
RenderMesh Skin(const Eigen::Vector3f& centre, float half_width, float half_height) {
  return MakeRectangleMesh(centre, {half_width, 0, 0}, {0, -half_height, 0}, 8, 0.3f);
}

// Draws one unjittered pass of `meshes` (the first carries the discs) and measures every disc.
std::vector<double> VisibleFractions(std::vector<RenderMesh> meshes,
                                     const std::vector<RenderDisc>& discs) {
  Rasterizer rasterizer(MakeTestCamera());
  AssignDiscsToTriangles(discs, 1.0f, meshes[0]);
  std::vector<const RenderMesh*> drawn;
  for (const RenderMesh& mesh : meshes) drawn.push_back(&mesh);
  rasterizer.BeginFrame();
  rasterizer.DrawPass(drawn, discs, RenderLighting(), Eigen::Vector2f::Zero(), 1.0f);
  std::vector<double> fractions;
  for (size_t d = 0; d < discs.size(); ++d) {
    fractions.push_back(MeasureDiscVisibility(
                            rasterizer, static_cast<int>(d), discs[d].centre_in_rig.cast<double>(),
                            discs[d].normal_in_rig.cast<double>(), discs[d].radius_mm)
                            .visible_fraction);
  }
  return fractions;
}

RenderDisc Disc(const Eigen::Vector3f& centre) {
  return {centre, kRadiusMm, kTowardsCamera, 1.0f, 200.0f};
}

// The share of a disc's area beyond a chord at `distance` (in radii) from its centre.
double SegmentShare(double distance) {
  return (std::acos(distance) - distance * std::sqrt(1 - distance * distance)) / std::numbers::pi;
}

TEST(MarkerVisibilityTest, ADiscOnSkinIsSeenWhole) {
  const Eigen::Vector3f centre(2, -1, kDistanceMm);
  EXPECT_NEAR(VisibleFractions({Skin(centre, 20, 20)}, {Disc(centre)})[0], 1.0, 0.01);
}

// The disc is drawn only over the skin it is stuck on: where the skin ends, under its rim, that
// part of it is not in the image. A cut 0.8 radii from the centre hides 5.2% of the disc, which
// the truth must report below 0.95 (the accuracy figures' line between whole and partly seen).
TEST(MarkerVisibilityTest, WhereTheSkinEndsThePartOfTheDiscBeyondIsNotSeen) {
  const Eigen::Vector3f centre(0, 0, kDistanceMm);
  for (const double cut : {0.0, 0.8}) {
    // Skin from the left up to x = cut * radius.
    const float right_edge = static_cast<float>(cut) * kRadiusMm;
    const RenderMesh skin = Skin({right_edge - 20, 0, kDistanceMm}, 20, 20);
    EXPECT_NEAR(VisibleFractions({skin}, {Disc(centre)})[0], 1 - SegmentShare(cut), 0.01)
        << "skin ending " << cut << " radii from the centre";
  }
}

TEST(MarkerVisibilityTest, WhatLiesInFrontHidesTheDisc) {
  const Eigen::Vector3f centre(0, 0, kDistanceMm);
  // A card 50 mm nearer, its edge through the disc's centre in the image.
  const RenderMesh card = Skin({0, 20 * (kDistanceMm - 50) / kDistanceMm, kDistanceMm - 50}, 20,
                               20 * (kDistanceMm - 50) / kDistanceMm);
  EXPECT_NEAR(VisibleFractions({Skin(centre, 20, 20), card}, {Disc(centre)})[0], 0.5, 0.01);
}

// Two touching stickers overlap: the one stuck on last covers part of the other.
TEST(MarkerVisibilityTest, ADiscStuckOverAnotherHidesItsPart) {
  const Eigen::Vector3f first(0, 0, kDistanceMm), second(kRadiusMm, 0, kDistanceMm);
  const std::vector<double> fractions =
      VisibleFractions({Skin(first, 20, 20)}, {Disc(first), Disc(second)});
  // Centres one radius apart: the lens they share is 2 x the segment beyond half a radius.
  EXPECT_NEAR(fractions[0], 1 - 2 * SegmentShare(0.5), 0.01);
  EXPECT_NEAR(fractions[1], 1.0, 0.01);
}

TEST(MarkerVisibilityTest, TheImageFrameCutsTheDisc) {
  // The disc's centre projects onto the image's left border (x = -0.5 px).
  const Camera camera = MakeTestCamera();
  const Eigen::Vector3f centre(static_cast<float>((-0.5 - camera.cx) * kDistanceMm / camera.fx), 0,
                               kDistanceMm);
  EXPECT_NEAR(VisibleFractions({Skin(centre, 20, 20)}, {Disc(centre)})[0], 0.5, 0.01);
}

}  // namespace
}  // namespace facecap
