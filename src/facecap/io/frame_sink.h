#pragma once

// Where a camera's frames go: a lossless FFV1 video in Matroska (cam0.mkv) or a folder of PNG
// images (cam0/000000.png, ...). Both are written atomically (util/atomic_file.h): frames go to
// a temporary file or folder that Close() renames into place, so a failed or interrupted run
// leaves no complete-looking video or folder.
//
// FFV1 through OpenCV's FFmpeg backend with isColor = false stores the frames as GRAY8 (pixel
// format Y800) and decodes them byte for byte, which the tests check.

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>

namespace facecap {

class FrameSink {
 public:
  virtual ~FrameSink() = default;  // Without Close(): the partial output is removed.

  // Appends one CV_8UC1 frame of the sink's size; throws facecap::Error (kFailure) otherwise.
  virtual void Write(const cv::Mat& grey) = 0;
  // Finishes the file or folder and moves it into place.
  virtual void Close() = 0;
  virtual const std::filesystem::path& path() const = 0;
  virtual int frames_written() const = 0;
};

// FFV1 video (lossless) at `fps`; the path should end in .mkv.
std::unique_ptr<FrameSink> OpenVideoSink(const std::filesystem::path& path, cv::Size size,
                                         double fps);

// A folder of PNG images 000000.png, ...; an existing folder of that name is replaced at Close().
std::unique_ptr<FrameSink> OpenImageFolderSink(const std::filesystem::path& folder, cv::Size size);

}  // namespace facecap
