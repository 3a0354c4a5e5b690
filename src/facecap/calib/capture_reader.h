#pragma once

// Reads a calibration capture folder: one image folder per camera (cam0/, cam1/, ...; files
// whose sorted order pairs simultaneous captures) or one video per camera (cam0.mkv, ...).
// Kept in this one file so that it can give way to the shared frame sources (io/) unchanged
// for its callers.

#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace facecap {

struct CaptureCamera {
  std::string name;              // Folder or video name without extension: "cam0".
  std::filesystem::path source;  // The folder or the video file.
  bool is_video = false;
  std::vector<std::filesystem::path> images;  // Image folders: the files in sorted order.
};

// The cameras of `dir`, ordered by name with numbers compared as numbers (cam2 before cam10).
// Throws facecap::Error (kBadInput) when `dir` is not a folder or holds neither image folders
// nor videos.
std::vector<CaptureCamera> ListCaptureCameras(const std::filesystem::path& dir);

// Calls `frame(index, name, image)` for every frame in order; `name` is the image file or
// "cam0.mkv frame 7". Throws facecap::Error (kBadInput) naming the file that cannot be read.
void ForEachCaptureFrame(
    const CaptureCamera& camera,
    const std::function<void(int index, const std::string& name, const cv::Mat& image)>& frame);

}  // namespace facecap
