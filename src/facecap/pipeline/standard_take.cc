#include "facecap/pipeline/standard_take.h"

#include "facecap/camera/standard_rigs.h"
#include "facecap/face/marker_layout.h"
#include "facecap/sim/face_performer.h"

namespace facecap {

Rig StandardTakeRig() { return MakePaperRig(); }

FaceTakeOptions StandardTakeOptions(const Rig& rig, int frames) {
  FaceTakeOptions options;
  options.frames = frames;
  options.target_in_rig = StandardRigTargetInRig(rig, StandardRigOptions());
  return options;
}

void WriteStandardTake(const FaceModel& model, const std::filesystem::path& take, int frames,
                       bool show_progress) {
  const Rig rig = StandardTakeRig();
  FaceTakeOptions options = StandardTakeOptions(rig, frames);
  options.show_progress = show_progress;
  const FacePerformer performer(model);
  WriteFaceTake(
      rig, performer, options,
      [&](const std::filesystem::path& path) { WriteLayout(model.layout, path); }, take);
}

InMemoryTake RenderStandardTake(const FaceModel& model, int frames) {
  InMemoryTake take;
  take.rig = StandardTakeRig();
  FaceTakeOptions options = StandardTakeOptions(take.rig, frames);
  options.show_progress = false;
  take.fps = options.fps;
  const FacePerformer performer(model);
  FaceTakeRenderer renderer(take.rig, performer, options);
  for (int f = 0; f < frames; ++f) take.frame_sets.push_back(renderer.Render(f).images);
  return take;
}

}  // namespace facecap
