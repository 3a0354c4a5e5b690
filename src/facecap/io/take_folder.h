#pragma once

// Names inside a take folder (DESIGN.md, Contracts): camera i's frames are cam<i>.mkv (one
// lossless video) or cam<i>/000000.png, ... (one image folder); rig.yaml and layout.yaml beside
// them; truth/ in simulated takes.

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "facecap/io/frame_sink.h"

namespace facecap {

enum class FrameFormat {
  kVideo,   // cam0.mkv: FFV1 in Matroska.
  kImages,  // cam0/000000.png, ...
};

// "mkv" or "png" (as given to --format); throws facecap::Error (kBadInput) otherwise.
FrameFormat ParseFrameFormat(const std::string& text);

std::filesystem::path TakeVideoPath(const std::filesystem::path& take, int camera);
std::filesystem::path TakeImageFolderPath(const std::filesystem::path& take, int camera);

// The sink for camera `camera` of a take in `format` (fps matters for videos only).
std::unique_ptr<FrameSink> OpenTakeFrameSink(const std::filesystem::path& take, int camera,
                                             FrameFormat format, cv::Size size, double fps);

}  // namespace facecap
