#pragma once

// The pipeline's speed on frame-sets held in memory (issue 9 item 8): what `facecap bench`
// prints and bench/pipeline_bench.cc measures. Video decoding is left out; everything from
// marker extraction to the expression solve is in.

#include "facecap/pipeline/frame_set_processor.h"
#include "facecap/pipeline/standard_take.h"

namespace facecap {

struct PipelineSpeed {
  int frame_sets = 0;       // Processed in all passes.
  int full_frame_sets = 0;  // Of them, examined whole.
  double wall_s = 0;
  double frame_sets_per_s = 0;
  StageTimes seconds_per_frame_set;
};

// Runs the take through a fresh processor (the tracker starts anew each pass) until at least
// `min_seconds` of wall time have passed; at least one pass.
PipelineSpeed MeasurePipelineSpeed(const InMemoryTake& take, const FaceModel& model,
                                   const PipelineOptions& options, double min_seconds);

}  // namespace facecap
