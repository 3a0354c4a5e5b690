#include "facecap/render/face_video.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "facecap/util/error.h"

namespace facecap {
namespace {

const cv::Scalar kStatusColoursBgr[] = {cv::Scalar(122, 220, 79), cv::Scalar(77, 193, 255),
                                        cv::Scalar(255, 125, 199)};

}  // namespace

void DrawMarkerOverlays(const std::vector<MarkerOverlay>& markers, cv::Mat* image_bgr) {
  for (const MarkerOverlay& marker : markers) {
    const cv::Scalar colour = kStatusColoursBgr[std::clamp(marker.status, 0, 2)];
    // Sub-pixel centres: cv::circle takes fixed-point coordinates with `shift` fractional bits.
    constexpr int kShift = 4;
    const cv::Point centre(cvRound(marker.pixel.x() * (1 << kShift)),
                           cvRound(marker.pixel.y() * (1 << kShift)));
    cv::circle(*image_bgr, centre, 6 << kShift, colour, 1, cv::LINE_AA, kShift);
  }
}

FaceVideoWriter::FaceVideoWriter(const std::filesystem::path& path, cv::Size camera_size,
                                 double fps)
    : file_(path), camera_size_(camera_size) {
  // H.264 needs even frame sizes.
  const cv::Size frame_size((2 * camera_size.width + 1) / 2 * 2, (camera_size.height + 1) / 2 * 2);
  writer_.open(file_.temporary_path().string(), cv::CAP_FFMPEG,
               cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, frame_size, true);
  if (!writer_.isOpened()) {
    throw Failure(path.string(), "cannot open an H.264 video for writing",
                  "OpenCV's FFmpeg backend (libopencv-videoio) is needed");
  }
  frame_ = cv::Mat(frame_size, CV_8UC3, cv::Scalar(0, 0, 0));
}

void FaceVideoWriter::Write(const cv::Mat& camera_image, const std::vector<MarkerOverlay>& markers,
                            const cv::Mat& face_render, const std::string& caption) {
  cv::Mat left = frame_(cv::Rect(0, 0, camera_size_.width, camera_size_.height));
  cv::Mat right = frame_(cv::Rect(camera_size_.width, 0, camera_size_.width, camera_size_.height));
  if (camera_image.channels() == 1) {
    cv::cvtColor(camera_image, left, cv::COLOR_GRAY2BGR);
  } else {
    camera_image.copyTo(left);
  }
  DrawMarkerOverlays(markers, &left);
  face_render.copyTo(right);
  cv::putText(frame_, caption, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  writer_.write(frame_);
}

void FaceVideoWriter::Close() {
  writer_.release();
  file_.Commit();
}

}  // namespace facecap
