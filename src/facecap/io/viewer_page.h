#pragma once

// viewer.html (issue 10): a static page that plays face.glb and the tracked markers in 3-D with
// the rig's camera frusta, a timeline slider and play/pause. three.js is bundled into the page
// and the take's data written into it, so it opens from disk with no network.

#include <filesystem>
#include <string>

#include "facecap/camera/rig.h"
#include "facecap/io/marker_trajectories.h"

namespace facecap {

struct ViewerPageInput {
  std::string title;
  const Rig* rig = nullptr;
  // Tracked markers in the rig frame; missing ones are hidden.
  const MarkerTrajectories* markers = nullptr;
  // The animated face (io/animated_glb.h), read and embedded into the page.
  std::filesystem::path face_glb;
};

// Writes atomically; throws facecap::Error naming what is missing.
void WriteViewerPage(const ViewerPageInput& input, const std::filesystem::path& path);

}  // namespace facecap
