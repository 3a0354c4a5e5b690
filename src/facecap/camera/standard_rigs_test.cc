#include "facecap/camera/standard_rigs.h"

#include <gtest/gtest.h>

namespace facecap {
namespace {

TEST(StandardRigs, PaperRigHasTheCamerasOfTheFigure) {
  const Rig rig = MakePaperRig();
  ASSERT_EQ(rig.size(), 3);
  ValidateRig(rig, "paper rig");
  EXPECT_NEAR(rig.BaselineMm(0, 1), 400, 1e-9);
  // C is 200 mm above the midpoint of A and B: sqrt(200^2 + 200^2) from each.
  EXPECT_NEAR(rig.BaselineMm(0, 2), std::sqrt(2.0) * 200, 1e-9);
  EXPECT_NEAR(rig.BaselineMm(1, 2), std::sqrt(2.0) * 200, 1e-9);
  // Camera C is above (rig y is down): its centre has negative y in camera 0's frame, roughly.
  const Eigen::Vector3d c_minus_midpoint =
      rig.cameras[2].CenterInRig() -
      0.5 * (rig.cameras[0].CenterInRig() + rig.cameras[1].CenterInRig());
  const Eigen::Vector3d up_in_rig =
      rig.cameras[0].cam_from_rig.rotation.transpose() * Eigen::Vector3d(0, -1, 0);
  EXPECT_GT(c_minus_midpoint.normalized().dot(up_in_rig), 0.95);
}

TEST(StandardRigs, EveryCameraSeesTheFaceNearTheImageCentre) {
  for (const Rig& rig : {MakePaperRig(), MakeArcRig(2), MakeArcRig(4), MakeArcRig(6)}) {
    const Eigen::Vector3d target = StandardRigTargetInRig(rig);
    // 800 mm in front of the rig; camera 0 of the paper rig stands 200 mm to the side.
    EXPECT_NEAR((target - rig.cameras[0].CenterInRig()).norm(), 800, 25);
    for (const Camera& camera : rig.cameras) {
      const std::optional<Eigen::Vector2d> pixel = camera.Project(target);
      ASSERT_TRUE(pixel.has_value());
      EXPECT_NEAR(pixel->x(), camera.cx, 1e-6) << camera.name;
      EXPECT_NEAR(pixel->y(), camera.cy, 1e-6) << camera.name;
    }
  }
}

TEST(StandardRigs, ArcRigCamerasAreDistinctAndNotCollinear) {
  const Rig rig = MakeArcRig(4);
  ASSERT_EQ(rig.size(), 4);
  ValidateRig(rig, "arc rig");
  for (int i = 0; i + 1 < rig.size(); ++i) EXPECT_GT(rig.BaselineMm(i, i + 1), 300);
  EXPECT_THROW(MakeArcRig(1), std::exception);
}

}  // namespace
}  // namespace facecap
