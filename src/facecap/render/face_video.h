#pragma once

// face.mp4 (issue 9): per frame, camera 0's image with the tracked markers drawn on it beside
// the re-animated face rendered from camera 0's viewpoint. H.264 in MP4 through OpenCV's FFmpeg
// backend, so that browsers and players open it; written to a temporary file and moved into
// place by Close(), so that an interrupted run leaves no video that looks whole.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "facecap/util/atomic_file.h"

namespace facecap {

// A tracked marker as drawn on the camera image.
struct MarkerOverlay {
  Eigen::Vector2d pixel;
  // 0 measured, 1 recovered, 2 filled (MarkerStatus order).
  int status = 0;
};

// Draws the markers as rings coloured by status (green measured, amber recovered, violet
// filled) on a BGR image.
void DrawMarkerOverlays(const std::vector<MarkerOverlay>& markers, cv::Mat* image_bgr);

class FaceVideoWriter {
 public:
  // Frames are camera_size wide twice (camera image | rendered face) and camera_size high.
  FaceVideoWriter(const std::filesystem::path& path, cv::Size camera_size, double fps);
  // camera_image: 8-bit grey or BGR of camera_size; face_render: BGR of camera_size.
  void Write(const cv::Mat& camera_image, const std::vector<MarkerOverlay>& markers,
             const cv::Mat& face_render, const std::string& caption);
  void Close();

 private:
  AtomicFile file_;
  cv::Size camera_size_;
  cv::VideoWriter writer_;
  cv::Mat frame_;
};

}  // namespace facecap
