#include "facecap/io/take_folder.h"

#include "facecap/util/error.h"

namespace facecap {
namespace fs = std::filesystem;

FrameFormat ParseFrameFormat(const std::string& text) {
  if (text == "mkv") return FrameFormat::kVideo;
  if (text == "png") return FrameFormat::kImages;
  throw BadInput("--format", "unknown frame format '" + text + "'",
                 "use mkv (one FFV1 video per camera) or png (one image folder per camera)");
}

fs::path TakeVideoPath(const fs::path& take, int camera) {
  return take / ("cam" + std::to_string(camera) + ".mkv");
}

fs::path TakeImageFolderPath(const fs::path& take, int camera) {
  return take / ("cam" + std::to_string(camera));
}

std::unique_ptr<FrameSink> OpenTakeFrameSink(const fs::path& take, int camera, FrameFormat format,
                                             cv::Size size, double fps) {
  if (format == FrameFormat::kVideo) return OpenVideoSink(TakeVideoPath(take, camera), size, fps);
  return OpenImageFolderSink(TakeImageFolderPath(take, camera), size);
}

}  // namespace facecap
