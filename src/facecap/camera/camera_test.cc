#include "facecap/camera/camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

namespace facecap {
namespace {

Camera StronglyDistortedCamera() {
  Camera camera;
  camera.name = "cam0";
  camera.image_width = 640;
  camera.image_height = 480;
  camera.fx = 600;
  camera.fy = 605;
  camera.cx = 322.5;
  camera.cy = 238.0;
  camera.distortion = {-0.3, 0.1, 0.001, -0.0015, -0.01};
  camera.cam_from_rig =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.05, -0.1, 0.02), Eigen::Vector3d(-200, 10, 30));
  return camera;
}

// Every pixel of a grid over the whole image, corners and edges included.
std::vector<Eigen::Vector2d> ImageGrid(const Camera& camera, int step) {
  std::vector<Eigen::Vector2d> pixels;
  for (int v = 0; v < camera.image_height; v += step) {
    for (int u = 0; u < camera.image_width; u += step) pixels.emplace_back(u, v);
    pixels.emplace_back(camera.image_width - 1, v);
  }
  for (int u = 0; u < camera.image_width; u += step)
    pixels.emplace_back(u, camera.image_height - 1);
  pixels.emplace_back(camera.image_width - 1, camera.image_height - 1);
  return pixels;
}

TEST(Camera, RoundTripOverTheWholeImageWithStrongDistortion) {
  const Camera camera = StronglyDistortedCamera();
  double worst_px = 0;
  for (const Eigen::Vector2d& pixel : ImageGrid(camera, 8)) {
    // pixel -> ray in the rig -> a point 700 mm along it -> project.
    const Eigen::Vector3d point_in_rig =
        camera.CenterInRig() + 700.0 * camera.PixelToRayInRig(pixel);
    const std::optional<Eigen::Vector2d> projected = camera.Project(point_in_rig);
    ASSERT_TRUE(projected.has_value());
    worst_px = std::max(worst_px, (*projected - pixel).norm());
  }
  EXPECT_LT(worst_px, 1e-6);
}

TEST(Camera, UndistortIsMorePreciseThanOpenCvAtTheCorners) {
  const Camera camera = StronglyDistortedCamera();
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const std::array<double, 5> d = camera.distortion.ToArray();
  const cv::Mat dist(1, 5, CV_64F, const_cast<double*>(d.data()));
  const Eigen::Vector2d corner(0, 0);
  std::vector<cv::Point2d> distorted = {{corner.x(), corner.y()}}, undistorted;
  cv::undistortPoints(distorted, undistorted, k, dist);
  auto reproject_error = [&](const Eigen::Vector2d& normalized) {
    const Eigen::Vector2d redistorted = camera.Distort(normalized);
    return (Eigen::Vector2d(camera.fx * redistorted.x() + camera.cx,
                            camera.fy * redistorted.y() + camera.cy) -
            corner)
        .norm();
  };
  const double ours_px = reproject_error(camera.PixelToNormalized(corner));
  const double opencv_px = reproject_error(Eigen::Vector2d(undistorted[0].x, undistorted[0].y));
  EXPECT_LT(ours_px, 1e-6);
  EXPECT_GT(opencv_px, 100 * ours_px);  // Why facecap does not use cv::undistortPoints.
}

TEST(Camera, ProjectionAgreesWithOpenCvProjectPoints) {
  const Camera camera = StronglyDistortedCamera();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> lateral(-250, 250), depth(500, 1500);
  std::vector<cv::Point3d> points_in_rig;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d in_cam(lateral(rng), lateral(rng), depth(rng));
    const Eigen::Vector3d in_rig = camera.cam_from_rig.Inverse() * in_cam;
    points_in_rig.emplace_back(in_rig.x(), in_rig.y(), in_rig.z());
  }
  const Eigen::Vector3d rvec_e = camera.cam_from_rig.RotationVector();
  const cv::Mat rvec = (cv::Mat_<double>(3, 1) << rvec_e.x(), rvec_e.y(), rvec_e.z());
  const Eigen::Vector3d& t = camera.cam_from_rig.translation;
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const std::array<double, 5> d = camera.distortion.ToArray();
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points_in_rig, rvec, tvec, k,
                    cv::Mat(1, 5, CV_64F, const_cast<double*>(d.data())), expected);
  for (size_t i = 0; i < points_in_rig.size(); ++i) {
    const std::optional<Eigen::Vector2d> ours =
        camera.Project(Eigen::Vector3d(points_in_rig[i].x, points_in_rig[i].y, points_in_rig[i].z));
    ASSERT_TRUE(ours.has_value());
    EXPECT_NEAR(ours->x(), expected[i].x, 1e-8);
    EXPECT_NEAR(ours->y(), expected[i].y, 1e-8);
  }
}

TEST(Camera, DistortionJacobianMatchesFiniteDifferences) {
  const Camera camera = StronglyDistortedCamera();
  const Eigen::Vector2d at(0.31, -0.22);
  Eigen::Matrix2d analytic;
  camera.Distort(at, &analytic);
  constexpr double h = 1e-7;
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector2d step = h * Eigen::Vector2d::Unit(axis);
    const Eigen::Vector2d numeric =
        (camera.Distort(at + step) - camera.Distort(at - step)) / (2 * h);
    EXPECT_LT((analytic.col(axis) - numeric).norm(), 1e-7);
  }
}

TEST(Camera, ProjectionJacobianMatchesFiniteDifferences) {
  const Camera camera = StronglyDistortedCamera();
  const Eigen::Vector3d at(120.0, -85.0, 600.0);  // mm, towards a corner of the image.
  Eigen::Matrix<double, 2, 3> analytic;
  const Eigen::Vector2d pixel = camera.ProjectFromCam(at, &analytic);
  EXPECT_EQ(pixel, camera.ProjectFromCam(at));
  constexpr double h = 1e-4;  // mm
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d step = h * Eigen::Vector3d::Unit(axis);
    const Eigen::Vector2d numeric =
        (camera.ProjectFromCam(at + step) - camera.ProjectFromCam(at - step)) / (2 * h);
    EXPECT_LT((analytic.col(axis) - numeric).norm(), 1e-6) << "axis " << axis;
  }
}

TEST(Camera, PointsBehindTheCameraDoNotProject) {
  const Camera camera = StronglyDistortedCamera();
  const Eigen::Vector3d behind = camera.cam_from_rig.Inverse() * Eigen::Vector3d(0, 0, -100);
  EXPECT_FALSE(camera.Project(behind).has_value());
}

TEST(Camera, CenterAndAxisFollowThePose) {
  const Camera camera = StronglyDistortedCamera();
  EXPECT_LT((camera.cam_from_rig * camera.CenterInRig()).norm(), 1e-9);
  const Eigen::Vector3d ahead = camera.CenterInRig() + 500 * camera.OpticalAxisInRig();
  const Eigen::Vector3d ahead_in_cam = camera.cam_from_rig * ahead;
  EXPECT_NEAR(ahead_in_cam.x(), 0, 1e-9);
  EXPECT_NEAR(ahead_in_cam.y(), 0, 1e-9);
  EXPECT_NEAR(ahead_in_cam.z(), 500, 1e-9);
}

}  // namespace
}  // namespace facecap
