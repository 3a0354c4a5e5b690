#include "facecap/render/face_video.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>

namespace facecap {
namespace {
namespace fs = std::filesystem;

TEST(FaceVideo, WritesPlayableSideBySideFrames) {
  const fs::path dir = fs::temp_directory_path() / ("facecap_video_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / "face.mp4";
  const cv::Size size(320, 240);
  {
    FaceVideoWriter writer(path, size, 30);
    for (int f = 0; f < 20; ++f) {
      cv::Mat camera(size, CV_8U, cv::Scalar(40));
      cv::Mat face(size, CV_8UC3, cv::Scalar(0, 0, 8 * f));  // Red grows over time.
      writer.Write(camera, {{Eigen::Vector2d(100.5, 120.25), 0}}, face, "frame");
    }
    EXPECT_FALSE(fs::exists(path));  // Not before Close.
    writer.Close();
  }
  ASSERT_TRUE(fs::exists(path));
  cv::VideoCapture capture(path.string());
  ASSERT_TRUE(capture.isOpened());
  EXPECT_EQ(static_cast<int>(capture.get(cv::CAP_PROP_FRAME_WIDTH)), 640);
  EXPECT_EQ(static_cast<int>(capture.get(cv::CAP_PROP_FRAME_HEIGHT)), 240);
  cv::Mat frame;
  int frames = 0, last_red = -1;
  while (capture.read(frame)) {
    const cv::Vec3b face_pixel = frame.at<cv::Vec3b>(200, 480);
    EXPECT_GE(face_pixel[2] + 6, last_red);  // Lossy, but the right half follows the face.
    last_red = face_pixel[2];
    // The marker ring is green around (100.5, 120.25) on the left half.
    const cv::Vec3b ring = frame.at<cv::Vec3b>(120, 106);
    EXPECT_GT(ring[1], ring[2] + 40);
    ++frames;
  }
  EXPECT_EQ(frames, 20);
  EXPECT_GT(last_red, 120);
}

TEST(FaceVideo, AnUnclosedVideoLeavesNothingBehind) {
  const fs::path dir =
      fs::temp_directory_path() / ("facecap_video_abort_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    FaceVideoWriter writer(dir / "face.mp4", cv::Size(64, 48), 30);
    writer.Write(cv::Mat(48, 64, CV_8U, cv::Scalar(0)), {}, cv::Mat(48, 64, CV_8UC3), "x");
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace facecap
