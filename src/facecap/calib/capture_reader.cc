#include "facecap/calib/capture_reader.h"

#include <algorithm>
#include <cctype>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <set>

#include "facecap/util/error.h"

namespace facecap {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kImageExtensions = {".png",  ".jpg", ".jpeg", ".bmp", ".tif",
                                                ".tiff", ".pgm", ".ppm",  ".webp"};
const std::set<std::string> kVideoExtensions = {".mkv", ".mp4", ".avi", ".mov"};

std::string LowerExtension(const fs::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return extension;
}

// "cam2" < "cam10": runs of digits compare by value.
bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t end_a = i, end_b = j;
      while (end_a < a.size() && std::isdigit(static_cast<unsigned char>(a[end_a]))) ++end_a;
      while (end_b < b.size() && std::isdigit(static_cast<unsigned char>(b[end_b]))) ++end_b;
      const std::string digits_a = a.substr(i, end_a - i), digits_b = b.substr(j, end_b - j);
      if (digits_a.size() != digits_b.size()) return digits_a.size() < digits_b.size();
      if (digits_a != digits_b) return digits_a < digits_b;
      i = end_a;
      j = end_b;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

}  // namespace

std::vector<CaptureCamera> ListCaptureCameras(const fs::path& dir) {
  if (!fs::is_directory(dir)) {
    throw BadInput(dir.string(), "is not a folder",
                   "give the folder that holds cam0/, cam1/, ... or cam0.mkv, cam1.mkv, ...");
  }
  std::vector<CaptureCamera> cameras;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    CaptureCamera camera;
    camera.source = entry.path();
    if (entry.is_directory()) {
      for (const fs::directory_entry& file : fs::directory_iterator(entry.path())) {
        if (file.is_regular_file() && kImageExtensions.contains(LowerExtension(file.path()))) {
          camera.images.push_back(file.path());
        }
      }
      if (camera.images.empty()) continue;
      std::sort(camera.images.begin(), camera.images.end(),
                [](const fs::path& a, const fs::path& b) {
                  return NaturalLess(a.filename().string(), b.filename().string());
                });
      camera.name = entry.path().filename().string();
    } else if (entry.is_regular_file() && kVideoExtensions.contains(LowerExtension(entry.path()))) {
      camera.is_video = true;
      camera.name = entry.path().stem().string();
    } else {
      continue;
    }
    cameras.push_back(camera);
  }
  if (cameras.empty()) {
    throw BadInput(dir.string(), "holds no camera image folders and no videos",
                   "put one folder of images (cam0/, cam1/, ...) or one video (cam0.mkv, ...) "
                   "per camera in it");
  }
  std::sort(cameras.begin(), cameras.end(), [](const CaptureCamera& a, const CaptureCamera& b) {
    return NaturalLess(a.name, b.name);
  });
  for (size_t i = 1; i < cameras.size(); ++i) {
    if (cameras[i].name == cameras[i - 1].name) {
      throw BadInput(dir.string(),
                     "camera '" + cameras[i].name + "' is there both as a folder and as a video",
                     "keep one of them");
    }
  }
  return cameras;
}

void ForEachCaptureFrame(
    const CaptureCamera& camera,
    const std::function<void(int index, const std::string& name, const cv::Mat& image)>& frame) {
  if (!camera.is_video) {
    for (size_t i = 0; i < camera.images.size(); ++i) {
      const cv::Mat image = cv::imread(camera.images[i].string(), cv::IMREAD_GRAYSCALE);
      if (image.empty()) {
        throw BadInput(camera.images[i].string(), "cannot be read as an image",
                       "remove it or replace it with a readable image");
      }
      frame(static_cast<int>(i), camera.images[i].string(), image);
    }
    return;
  }
  cv::VideoCapture video(camera.source.string());
  if (!video.isOpened()) {
    throw BadInput(camera.source.string(), "cannot be opened as a video");
  }
  cv::Mat image;
  for (int index = 0; video.read(image); ++index) {
    frame(index, camera.source.filename().string() + " frame " + std::to_string(index), image);
  }
}

}  // namespace facecap
