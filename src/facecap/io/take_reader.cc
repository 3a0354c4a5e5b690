#include "facecap/io/take_reader.h"

#include <algorithm>

#include "facecap/camera/rig_io.h"
#include "facecap/util/error.h"

namespace facecap {
namespace fs = std::filesystem;

namespace {

// The first of cam<i>.mkv, cam<i>/, <name>.mkv, <name>/ that exists.
std::optional<fs::path> FindCameraSource(const fs::path& take, int index, const std::string& name) {
  const std::vector<fs::path> candidates = {TakeVideoPath(take, index),
                                            TakeImageFolderPath(take, index),
                                            take / (name + ".mkv"), take / name};
  for (const fs::path& candidate : candidates) {
    if (fs::exists(candidate)) return candidate;
  }
  return std::nullopt;
}

}  // namespace

TakeReader::TakeReader(const fs::path& take, const TakeReaderOptions& options) : folder_(take) {
  if (!fs::is_directory(take)) {
    throw BadInput(take.string(), "take folder not found", "give the folder holding rig.yaml");
  }
  rig_ = ReadRig(take / "rig.yaml");
  if (fs::is_regular_file(take / "layout.yaml")) layout_path_ = take / "layout.yaml";

  for (int i = 0; i < rig_.size(); ++i) {
    const Camera& camera = rig_.cameras[i];
    const std::optional<fs::path> path = FindCameraSource(take, i, camera.name);
    if (!path) {
      throw BadInput(take.string() + ": camera " + std::to_string(i) + " '" + camera.name + "'",
                     "has no frames: neither " + TakeVideoPath(take, i).filename().string() +
                         " nor " + TakeImageFolderPath(take, i).filename().string() + "/ exists",
                     "put one video or image folder per camera of rig.yaml in the take");
    }
    std::unique_ptr<FrameSource> source = OpenFrameSource(*path);
    const cv::Size rig_size(camera.image_width, camera.image_height);
    if (source->image_size() != rig_size) {
      throw BadInput(path->string() + ": camera " + std::to_string(i) + " '" + camera.name + "'",
                     "frames are " + std::to_string(source->image_size().width) + "x" +
                         std::to_string(source->image_size().height) + " but rig.yaml says " +
                         std::to_string(rig_size.width) + "x" + std::to_string(rig_size.height),
                     "use the rig.yaml calibrated for these cameras at this resolution");
    }
    sources_.push_back(std::move(source));
  }

  const auto [shortest, longest] = std::minmax_element(
      sources_.begin(), sources_.end(),
      [](const auto& a, const auto& b) { return a->frame_count() < b->frame_count(); });
  frame_count_ = (*shortest)->frame_count();
  if ((*shortest)->frame_count() != (*longest)->frame_count()) {
    std::string counts;
    for (const auto& source : sources_) {
      counts += (counts.empty() ? "" : ", ") + source->path().filename().string() + " has " +
                std::to_string(source->frame_count());
    }
    if (!options.allow_different_frame_counts) {
      throw BadInput(take.string(), "the cameras have different frame counts: " + counts,
                     "trim the videos to the same frames, or allow different frame counts");
    }
    notes_.push_back("cameras have different frame counts (" + counts + "); reading the first " +
                     std::to_string(frame_count_) + " frame-sets, the later frames are ignored");
  }
}

std::vector<cv::Mat> TakeReader::ReadFrameSet(int frame) {
  if (frame < 0 || frame >= frame_count_) {
    throw BadInput(folder_.string() + ": frame " + std::to_string(frame),
                   "out of range: the take has " + std::to_string(frame_count_) + " frame-sets");
  }
  std::vector<cv::Mat> images;
  images.reserve(sources_.size());
  for (auto& source : sources_) images.push_back(source->Read(frame));
  return images;
}

}  // namespace facecap
