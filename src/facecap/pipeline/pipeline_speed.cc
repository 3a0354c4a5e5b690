#include "facecap/pipeline/pipeline_speed.h"

#include <chrono>

namespace facecap {

PipelineSpeed MeasurePipelineSpeed(const InMemoryTake& take, const FaceModel& model,
                                   const PipelineOptions& options, double min_seconds) {
  PipelineSpeed speed;
  StageTimes sum;
  const auto start = std::chrono::steady_clock::now();
  do {
    FrameSetProcessor processor(take.rig, model, options);
    const auto pass_start = std::chrono::steady_clock::now();
    for (size_t f = 0; f < take.frame_sets.size(); ++f) {
      const FrameSetResult result =
          processor.Process(static_cast<int>(f), f / take.fps, take.frame_sets[f]);
      speed.full_frame_sets += result.full_frame;
    }
    speed.wall_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - pass_start).count();
    speed.frame_sets += static_cast<int>(take.frame_sets.size());
    sum.detect_s += processor.times().detect_s;
    sum.reconstruct_s += processor.times().reconstruct_s;
    sum.track_s += processor.times().track_s;
    sum.solve_s += processor.times().solve_s;
  } while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() <
           min_seconds);
  speed.frame_sets_per_s = speed.frame_sets / speed.wall_s;
  speed.seconds_per_frame_set = {sum.detect_s / speed.frame_sets,
                                 sum.reconstruct_s / speed.frame_sets,
                                 sum.track_s / speed.frame_sets, sum.solve_s / speed.frame_sets};
  return speed;
}

}  // namespace facecap
