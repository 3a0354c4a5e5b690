// The whole per-frame pipeline (marker extraction, reconstruction, tracking, expression solve)
// on the standard take rendered into memory, three 640x480 cameras (issue 9 item 8). Baseline:
// the same pipeline examining the whole images every frame, as without the tracker's predictions
// (NOTES.md 7); the window mode's gain is the ratio of the two. One iteration is a pass over the
// take from its first frame with a fresh tracker; items are frame-sets.

#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "facecap/face/face_model.h"
#include "facecap/pipeline/frame_set_processor.h"
#include "facecap/pipeline/parallel_for.h"
#include "facecap/pipeline/standard_take.h"

namespace facecap {
namespace {

constexpr int kFrames = 60;

struct Scene {
  FaceModel model = DefaultFaceModel();
  InMemoryTake take = RenderStandardTake(model, kFrames);
};

const Scene& GetScene() {
  static const Scene scene;
  return scene;
}

void RunPasses(benchmark::State& state, const PipelineOptions& options) {
  cv::setNumThreads(1);
  const Scene& scene = GetScene();
  for (auto _ : state) {
    // The processor's set-up (the face model's bases) is done once for a take and
    // not timed, as in `facecap bench` (pipeline/pipeline_speed.h).
    state.PauseTiming();
    FrameSetProcessor processor(scene.take.rig, scene.model, options);
    state.ResumeTiming();
    for (int f = 0; f < kFrames; ++f) {
      benchmark::DoNotOptimize(processor.Process(f, f / scene.take.fps, scene.take.frame_sets[f]));
    }
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
}

void BM_PipelineWindowMode(benchmark::State& state) { RunPasses(state, PipelineOptions()); }

void BM_PipelineWindowModeCamerasInParallel(benchmark::State& state) {
  PipelineOptions options;
  options.threads = ThreadsForTasks(3);
  RunPasses(state, options);
}

void BM_BaselineFullFrameEveryFrame(benchmark::State& state) {
  PipelineOptions options;
  options.window_mode = false;
  RunPasses(state, options);
}

BENCHMARK(BM_PipelineWindowMode)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PipelineWindowModeCamerasInParallel)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BaselineFullFrameEveryFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace facecap

BENCHMARK_MAIN();
