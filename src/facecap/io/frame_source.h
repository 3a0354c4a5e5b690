#pragma once

// Where a camera's frames come from (DESIGN.md, Contracts: the take folder): one lossless video
// per camera (cam0.mkv, FFV1 through OpenCV videoio) or one folder of numbered images per camera
// (cam0/000000.png, ...). Frames are 8-bit grey (CV_8UC1); colour input is converted to grey.

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace facecap {

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // The file or folder the frames come from, for messages.
  virtual const std::filesystem::path& path() const = 0;
  virtual int frame_count() const = 0;
  virtual cv::Size image_size() const = 0;

  // Frame `frame` (0-based) as CV_8UC1. Reading in increasing order is the fast path; a video
  // reopens to go back. Throws facecap::Error (kBadInput) naming the file and the frame when the
  // frame cannot be decoded (truncated or corrupt file) or its size differs from image_size().
  virtual cv::Mat Read(int frame) = 0;
};

// Opens a video file through OpenCV's FFmpeg backend. Throws facecap::Error (kBadInput) naming
// the file when it is missing or cannot be opened as a video.
std::unique_ptr<FrameSource> OpenVideoSource(const std::filesystem::path& path);

// Opens a folder of images named 000000.png, 000001.png, ... (six digits, from 0, without gaps).
// Throws facecap::Error (kBadInput) naming the folder, or the first missing file.
std::unique_ptr<FrameSource> OpenImageFolderSource(const std::filesystem::path& folder);

// A folder -> OpenImageFolderSource, a file -> OpenVideoSource.
std::unique_ptr<FrameSource> OpenFrameSource(const std::filesystem::path& path);

// The name of frame `frame` in an image folder: "000042.png".
std::string ImageFileName(int frame);

}  // namespace facecap
