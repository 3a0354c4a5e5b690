#pragma once

// A take folder (DESIGN.md, Contracts): rig.yaml, one video (cam0.mkv, ...) or image folder
// (cam0/000000.png, ...) per camera, optionally layout.yaml; a simulated take also has truth/.
// Camera i's frames are found as cam<i>.mkv or cam<i>/ (the index in rig.yaml), else under the
// camera's own name from rig.yaml (<name>.mkv or <name>/).

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "facecap/camera/rig.h"
#include "facecap/io/frame_source.h"
#include "facecap/io/take_folder.h"

namespace facecap {

struct TakeReaderOptions {
  // Cameras that stopped at different times: when true the take is read up to the shortest
  // camera's last frame (the frames after it have no complete frame-set) and the difference is
  // reported in TakeReader::notes(); when false it is an error naming the cameras and counts.
  bool allow_different_frame_counts = true;
};

class TakeReader {
 public:
  // Opens the take: reads and validates rig.yaml, finds every camera's source and checks that
  // its image size equals the rig's. Throws facecap::Error (kBadInput) naming the file, the
  // camera and both sizes, or the camera without a source.
  explicit TakeReader(const std::filesystem::path& take, const TakeReaderOptions& options = {});

  const std::filesystem::path& folder() const { return folder_; }
  const Rig& rig() const { return rig_; }
  // layout.yaml when the take has one (the face layer reads it).
  const std::optional<std::filesystem::path>& layout_path() const { return layout_path_; }
  int camera_count() const { return static_cast<int>(sources_.size()); }
  // Frame-sets in the take: the shortest camera's frame count (see TakeReaderOptions).
  int frame_count() const { return frame_count_; }
  FrameSource& source(int camera) { return *sources_.at(camera); }
  // Things the reader decided that a user should hear of ("cam2.mkv has 298 frames, ...").
  const std::vector<std::string>& notes() const { return notes_; }

  // One frame-set: image i is camera i's frame `frame` (CV_8UC1). Throws facecap::Error naming
  // the file and the frame when a frame cannot be decoded.
  std::vector<cv::Mat> ReadFrameSet(int frame);

 private:
  std::filesystem::path folder_;
  Rig rig_;
  std::optional<std::filesystem::path> layout_path_;
  std::vector<std::unique_ptr<FrameSource>> sources_;
  int frame_count_ = 0;
  std::vector<std::string> notes_;
};

}  // namespace facecap
