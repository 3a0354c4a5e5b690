#pragma once

// The standard simulated take of facecap demo, facecap bench and the pipeline's tests: the
// paper's three-camera rig at 640x480, the default face performing the standard script
// (sim/performance.h), written as a take folder with truth/ (sim/face_take.h) or rendered into
// memory.

#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "facecap/camera/rig.h"
#include "facecap/face/face_model.h"
#include "facecap/sim/face_take.h"

namespace facecap {

// The paper's rig (camera/standard_rigs.h) and the face take options aimed at its target.
Rig StandardTakeRig();
FaceTakeOptions StandardTakeOptions(const Rig& rig, int frames);

// Writes the take (rig.yaml, layout.yaml, cam*.mkv, truth/) into `take`.
void WriteStandardTake(const FaceModel& model, const std::filesystem::path& take, int frames,
                       bool show_progress);

// The standard take's first `frames` frame-sets rendered into memory (no video coding), for
// measuring the pipeline alone.
struct InMemoryTake {
  Rig rig;
  double fps = 30;
  std::vector<std::vector<cv::Mat>> frame_sets;  // [frame][camera], CV_8UC1.
};
InMemoryTake RenderStandardTake(const FaceModel& model, int frames);

}  // namespace facecap
