// Tracking one frame of 50 markers (three spurious points, 0.1 mm noise) with the knowledge-based
// tracker (prediction by Eq. 2, gated assignment, Horn; NOTES.md 4.4) against the baseline of
// labelling every frame from scratch without prediction (statistic method + assignment ICP from
// the four sign choices, as the initial stage does): what the prediction buys per frame.

#include <benchmark/benchmark.h>

#include <cmath>

#include "facecap/geometry/congruent_triangles.h"
#include "facecap/track/initial_labelling.h"
#include "facecap/track/synthetic_take.h"
#include "facecap/track/tracker.h"

namespace {

constexpr int kFrames = 300;

const std::vector<facecap::ScriptedFrame>& Frames() {
  static const std::vector<facecap::ScriptedFrame> frames = [] {
    const facecap::MarkerTemplate layout = facecap::MakeTestTemplate();
    facecap::TakeScript script;
    script.rig_from_face = [](int f) {
      const double s = f / 30.0;
      return facecap::HeadPose(35 * std::sin(0.5 * s), 20 * std::sin(0.37 * s),
                               15 * std::sin(0.29 * s), {60 * std::sin(0.21 * s), 0, 0});
    };
    script.expression = [](int f) {
      return facecap::TestExpression{0.5 - 0.5 * std::cos(f * 0.2), 0.3, 0.5};
    };
    script.noise_mm = 0.1;
    script.spurious_points = 3;
    std::vector<facecap::ScriptedFrame> out;
    for (int f = 0; f < kFrames; ++f) out.push_back(facecap::MakeScriptedFrame(layout, script, f));
    return out;
  }();
  return frames;
}

void BM_TrackTake(benchmark::State& state) {
  const facecap::MarkerTemplate layout = facecap::MakeTestTemplate();
  int case_one = 0;
  for (auto _ : state) {
    facecap::Tracker tracker(layout);
    for (int f = 0; f < kFrames; ++f) {
      benchmark::DoNotOptimize(tracker.Track(f, f / 30.0, Frames()[f].points_in_rig));
    }
    case_one = tracker.summary().cases.at(1);
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["case1_frames"] = case_one;
}
BENCHMARK(BM_TrackTake)->Unit(benchmark::kMillisecond);

// The baseline: every frame registered without prediction.
void BM_LabelEveryFrameFromScratch(benchmark::State& state) {
  const facecap::MarkerTemplate layout = facecap::MakeTestTemplate();
  int labelled = 0;
  for (auto _ : state) {
    labelled = 0;
    for (int f = 0; f < kFrames; ++f) {
      const facecap::InitialLabelling labelling =
          facecap::LabelInitialFrame(layout, Frames()[f].points_in_rig);
      labelled += labelling.labelled;
    }
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["labels_per_frame"] = static_cast<double>(labelled) / kFrames;
}
BENCHMARK(BM_LabelEveryFrameFromScratch)->Unit(benchmark::kMillisecond);

// The congruent-triangle start of the initial stage alone (Case 2's search over the whole face):
// the template's triangles against a frame's points, with the initial stage's support.
void BM_LargestCongruentTriangle(benchmark::State& state) {
  const facecap::MarkerTemplate layout = facecap::MakeTestTemplate();
  const std::vector<Eigen::Vector3d> neutral = layout.NeutralPositions();
  facecap::CongruentTriangleOptions options = facecap::InitialLabellingOptions{}.triangle;
  options.min_support = layout.size() / 2;
  int found = 0;
  for (auto _ : state) {
    found = 0;
    for (int f = 0; f < kFrames; f += 30) {
      found += facecap::FindLargestCongruentTriangle(neutral, Frames()[f].points_in_rig, options)
                   .found();
    }
  }
  state.SetItemsProcessed(state.iterations() * (kFrames / 30));
  state.counters["found_per_frame"] = found / (kFrames / 30.0);
}
BENCHMARK(BM_LargestCongruentTriangle)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
