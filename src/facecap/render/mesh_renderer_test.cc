#include "facecap/render/mesh_renderer.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "facecap/camera/standard_rigs.h"

namespace facecap {
namespace {

Camera UndistortedCamera0() {
  Camera camera = MakePaperRig().cameras[0];
  camera.distortion = {};
  return camera;
}

// A square of side `size` mm facing the camera at `depth` mm along its axis, in the rig frame.
void AddSquare(const Camera& camera, double depth, double size, Eigen::Vector2d offset,
               std::vector<Eigen::Vector3d>* positions, std::vector<Eigen::Vector3d>* normals,
               std::vector<Eigen::Vector3i>* triangles) {
  const Rigid3 rig_from_cam = camera.cam_from_rig.Inverse();
  const int first = static_cast<int>(positions->size());
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1),
                                        Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)}) {
    const Eigen::Vector2d xy = offset + 0.5 * size * corner;
    positions->push_back(rig_from_cam * Eigen::Vector3d(xy.x(), xy.y(), depth));
    normals->push_back(rig_from_cam.rotation * Eigen::Vector3d(0, 0, -1));
  }
  triangles->push_back({first, first + 1, first + 2});
  triangles->push_back({first, first + 2, first + 3});
}

TEST(MeshRenderer, SilhouetteMatchesTheProjectedPolygon) {
  const Camera camera = UndistortedCamera0();
  std::vector<Eigen::Vector3d> positions, normals;
  std::vector<Eigen::Vector3i> triangles;
  AddSquare(camera, 800, 100, Eigen::Vector2d(20, -10), &positions, &normals, &triangles);
  MeshRenderer renderer(camera);
  renderer.SetTriangles(triangles);
  const cv::Mat image = renderer.Render(positions, normals);
  ASSERT_EQ(image.cols, camera.image_width);
  ASSERT_EQ(image.rows, camera.image_height);

  // Reference: the four corners projected by Camera and filled by OpenCV.
  std::vector<cv::Point> corners;
  for (const Eigen::Vector3d& position : positions) {
    const Eigen::Vector2d pixel = *camera.Project(position);
    corners.emplace_back(cvRound(pixel.x()), cvRound(pixel.y()));
  }
  cv::Mat expected = cv::Mat::zeros(image.size(), CV_8U);
  cv::fillConvexPoly(expected, corners, 255);
  cv::Mat grey, rendered;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::threshold(grey, rendered, 80, 255, cv::THRESH_BINARY);
  const double intersection = cv::countNonZero(rendered & expected);
  const double union_area = cv::countNonZero(rendered | expected);
  EXPECT_GT(intersection / union_area, 0.98);
  EXPECT_GT(cv::countNonZero(expected), 10000);  // 100 mm at 800 mm and f = 1200: 150 px.
}

TEST(MeshRenderer, TheNearerSurfaceHidesTheFartherOne) {
  const Camera camera = UndistortedCamera0();
  std::vector<Eigen::Vector3d> positions, normals;
  std::vector<Eigen::Vector3i> triangles;
  // Far square first in the draw order, then a near one turned away (darker) over its centre.
  AddSquare(camera, 900, 200, Eigen::Vector2d(0, 0), &positions, &normals, &triangles);
  AddSquare(camera, 700, 50, Eigen::Vector2d(0, 0), &positions, &normals, &triangles);
  const Rigid3 rig_from_cam = camera.cam_from_rig.Inverse();
  for (int i = 4; i < 8; ++i) {
    normals[i] = rig_from_cam.rotation * Eigen::Vector3d(0.9, 0, -0.436).normalized();
  }
  MeshRenderer renderer(camera);
  renderer.SetTriangles(triangles);
  const cv::Mat image = renderer.Render(positions, normals);
  const Eigen::Vector2d centre = *camera.Project(rig_from_cam * Eigen::Vector3d(0, 0, 700));
  const Eigen::Vector2d far_part = *camera.Project(rig_from_cam * Eigen::Vector3d(70, 0, 900));
  const cv::Vec3b near_colour = image.at<cv::Vec3b>(cvRound(centre.y()), cvRound(centre.x()));
  const cv::Vec3b far_colour = image.at<cv::Vec3b>(cvRound(far_part.y()), cvRound(far_part.x()));
  // Lambert: the turned square is darker than the one facing the light at the camera.
  EXPECT_LT(near_colour[2] + 30, far_colour[2]);
  EXPECT_GT(near_colour[2], 60);  // Lit, not background.
}

}  // namespace
}  // namespace facecap
