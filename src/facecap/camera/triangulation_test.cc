#include "facecap/camera/triangulation.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "facecap/camera/standard_rigs.h"

namespace facecap {
namespace {

std::vector<Eigen::Vector3d> PointsNearTarget(const Rig& rig, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> offset(-80, 80);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < count; ++k) {
    points.push_back(StandardRigTargetInRig(rig) +
                     Eigen::Vector3d(offset(rng), offset(rng), offset(rng)));
  }
  return points;
}

TEST(Triangulation, AgreesWithOpenCvOnTwoNoiseFreeViews) {
  const Rig rig = MakePaperRig();
  cv::Mat projection[2];
  for (int camera = 0; camera < 2; ++camera) {
    const Eigen::Matrix<double, 3, 4, Eigen::RowMajor> pose =
        rig.cameras[camera].cam_from_rig.ToMatrix();
    cv::Mat(3, 4, CV_64F, const_cast<double*>(pose.data())).copyTo(projection[camera]);
  }
  for (const Eigen::Vector3d& truth : PointsNearTarget(rig, 50, 1)) {
    std::array<TriangulationView, 2> views;
    std::vector<cv::Point2d> normalized[2];
    for (int camera = 0; camera < 2; ++camera) {
      views[camera] =
          MakeTriangulationView(rig.cameras[camera], *rig.cameras[camera].Project(truth));
      normalized[camera].emplace_back(views[camera].normalized.x(), views[camera].normalized.y());
    }
    cv::Mat homogeneous;
    cv::triangulatePoints(projection[0], projection[1], normalized[0], normalized[1], homogeneous);
    const Eigen::Vector3d opencv(homogeneous.at<double>(0) / homogeneous.at<double>(3),
                                 homogeneous.at<double>(1) / homogeneous.at<double>(3),
                                 homogeneous.at<double>(2) / homogeneous.at<double>(3));
    const TriangulatedPoint ours = Triangulate(views);
    ASSERT_TRUE(ours.ok());
    EXPECT_LT((ours.point_in_rig - opencv).norm(), 1e-6);
    EXPECT_LT((ours.point_in_rig - truth).norm(), 1e-6);
    EXPECT_LT((*TriangulateLinear(views) - truth).norm(), 1e-6);
  }
}

TEST(Triangulation, GaussNewtonLowersTheReprojectionErrorOfTheDltWithNoise) {
  const Rig rig = MakeArcRig(4);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.3);
  double linear_sum = 0, refined_sum = 0;
  for (const Eigen::Vector3d& truth : PointsNearTarget(rig, 200, 2)) {
    std::vector<TriangulationView> views;
    for (const Camera& camera : rig.cameras) {
      views.push_back(MakeTriangulationView(
          camera, *camera.Project(truth) + Eigen::Vector2d(noise(rng), noise(rng))));
    }
    const Eigen::Vector3d linear = *TriangulateLinear(views);
    const TriangulatedPoint refined = Triangulate(views);
    ASSERT_TRUE(refined.ok());
    const double linear_rms = ReprojectionRmsPx(views, 0xF, linear);
    EXPECT_LE(refined.reprojection_rms_px, linear_rms + 1e-12);
    EXPECT_NEAR(refined.reprojection_rms_px, ReprojectionRmsPx(views, 0xF, refined.point_in_rig),
                1e-12);
    // Within the step tolerance of the optimum that Gauss-Newton re-linearised to 1e-12 mm
    // reaches, although the default solve mostly stops after one linearisation.
    TriangulationOptions converged;
    converged.step_tolerance_mm = 1e-12;
    converged.max_iterations = 50;
    EXPECT_LT((refined.point_in_rig - Triangulate(views, converged).point_in_rig).norm(),
              TriangulationOptions().step_tolerance_mm);
    // A minimum: no small move along an axis lowers the error.
    for (int axis = 0; axis < 3; ++axis) {
      for (const double step : {-1e-3, 1e-3}) {
        EXPECT_GE(ReprojectionRmsPx(views, 0xF,
                                    refined.point_in_rig + step * Eigen::Vector3d::Unit(axis)),
                  refined.reprojection_rms_px - 1e-12);
      }
    }
    linear_sum += linear_rms;
    refined_sum += refined.reprojection_rms_px;
  }
  // The DLT on normalised coordinates is already close: the gain is small but real.
  EXPECT_LT(refined_sum, linear_sum - 1e-3);
}

TEST(Triangulation, RetriesWithoutASpuriousView) {
  const Rig rig = MakeArcRig(4);
  const Eigen::Vector3d truth = StandardRigTargetInRig(rig);
  std::vector<TriangulationView> views;
  for (const Camera& camera : rig.cameras) {
    views.push_back(MakeTriangulationView(camera, *camera.Project(truth)));
  }
  views[2] = MakeTriangulationView(rig.cameras[2], views[2].pixel + Eigen::Vector2d(8, -5));
  const TriangulatedPoint point = Triangulate(views);
  ASSERT_TRUE(point.ok());
  EXPECT_EQ(point.dropped_view, 2);
  EXPECT_EQ(point.views_used, 0b1011u);
  EXPECT_LT((point.point_in_rig - truth).norm(), 1e-6);
  TriangulationOptions no_retry;
  no_retry.retry_without_worst_view = false;
  EXPECT_EQ(Triangulate(views, no_retry).status, TriangulationStatus::kReprojectionTooLarge);
}

TEST(Triangulation, ReportsDegenerateInput) {
  const Rig rig = MakePaperRig();
  const Eigen::Vector3d truth = StandardRigTargetInRig(rig);
  const TriangulationView view =
      MakeTriangulationView(rig.cameras[0], *rig.cameras[0].Project(truth));
  EXPECT_EQ(Triangulate(std::vector<TriangulationView>{view}).status,
            TriangulationStatus::kDegenerate);
  EXPECT_EQ(Triangulate(std::vector<TriangulationView>{view, view}).status,
            TriangulationStatus::kDegenerate);
}

}  // namespace
}  // namespace facecap
