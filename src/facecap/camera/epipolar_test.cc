#include "facecap/camera/epipolar.h"

#include <gtest/gtest.h>

#include "facecap/camera/standard_rigs.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// The slow reference: the ray sampled densely inside the depth range, each sample projected
// through j's distortion, the smallest pixel distance to `pixel_j`.
double PolylineDistancePx(const Rig& rig, int i, const Eigen::Vector2d& pixel_i, int j,
                          const Eigen::Vector2d& pixel_j, const DepthRange& range) {
  const Eigen::Vector3d center = rig.cameras[i].CenterInRig();
  const Eigen::Vector3d ray = rig.cameras[i].PixelToRayInRig(pixel_i);
  const DepthAxis axis = DepthAxis::OfCamera(rig.cameras[0]);
  double best = 1e300;
  for (int k = 0; k <= 20000; ++k) {
    const double depth = range.near_mm + (range.far_mm - range.near_mm) * k / 20000.0;
    const double s = (depth - axis.DepthOf(center)) / axis.direction_in_rig.dot(ray);
    const std::optional<Eigen::Vector2d> projected = rig.cameras[j].Project(center + s * ray);
    if (projected) best = std::min(best, (*projected - pixel_j).norm());
  }
  return best;
}

TEST(Epipolar, SegmentDistanceMatchesTheSampledCurvedImageOfTheRay) {
  const Rig rig = MakePaperRig();
  const DepthRange range;
  const Eigen::Vector3d target = StandardRigTargetInRig(rig);
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(60, -80, 20), Eigen::Vector3d(-70, 90, -30)}) {
    const Eigen::Vector3d point = target + offset;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (i == j) continue;
        const Eigen::Vector2d pixel_i = *rig.cameras[i].Project(point);
        const Eigen::Vector2d pixel_j = *rig.cameras[j].Project(point);
        const EpipolarSegment segment = EpipolarSegmentOfPixel(rig, i, pixel_i, j, range);
        ASSERT_TRUE(segment.valid);
        EXPECT_LT(DistanceToSegmentPx(segment, rig.cameras[j], pixel_j), 1e-6);
        for (const Eigen::Vector2d& shift : {Eigen::Vector2d(1.5, 0), Eigen::Vector2d(0, -3)}) {
          const double reference = PolylineDistancePx(rig, i, pixel_i, j, pixel_j + shift, range);
          EXPECT_NEAR(DistanceToSegmentPx(segment, rig.cameras[j], pixel_j + shift), reference,
                      0.02 * reference + 0.03);  // 0.03 px: the sampling of the reference.
        }
      }
    }
  }
}

TEST(Epipolar, PointsOutsideTheDepthRangeAreOffTheSegment) {
  const Rig rig = MakePaperRig();
  const Eigen::Vector3d target = StandardRigTargetInRig(rig);
  const Eigen::Vector3d far_point = target * (2000 / target.z());
  const EpipolarSegment segment =
      EpipolarSegmentOfPixel(rig, 0, *rig.cameras[0].Project(far_point), 1, {});
  const double distance =
      DistanceToSegmentPx(segment, rig.cameras[1], *rig.cameras[1].Project(far_point));
  EXPECT_GT(distance, 20);
  EXPECT_LT(DistanceToSegmentPx(
                EpipolarSegmentOfPixel(rig, 0, *rig.cameras[0].Project(far_point), 1, {400, 2500}),
                rig.cameras[1], *rig.cameras[1].Project(far_point)),
            1e-6);
}

TEST(Epipolar, DepthRangeIsChecked) {
  EXPECT_NO_THROW(DepthRange{}.Check());
  EXPECT_THROW((DepthRange{-1, 100}.Check()), Error);
  EXPECT_THROW((DepthRange{500, 500}.Check()), Error);
}

}  // namespace
}  // namespace facecap
