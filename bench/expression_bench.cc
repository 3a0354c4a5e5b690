// The per-frame expression solve of the face model (pipeline/expression_solver.h) on the default
// face: markers of the sequential model (as the simulator deforms) blending from one named
// expression to the next over 30 frames, each frame warm-started from the last. The sequential
// fit beside the paper's linear solve alone, its baseline, in the same run.

#include <benchmark/benchmark.h>

#include <memory>
#include <optional>
#include <vector>

#include "facecap/face/deformation.h"
#include "facecap/face/expressions.h"
#include "facecap/face/face_model.h"
#include "facecap/pipeline/expression_solver.h"

namespace {

struct Frames {
  facecap::FaceModel model = facecap::DefaultFaceModel();
  std::vector<std::vector<Eigen::Vector3d>> displacements;  // Per frame, per marker.
};

const Frames& BenchFrames() {
  static const Frames* frames = [] {
    auto* f = new Frames;
    const facecap::FaceDeformer deformer(f->model);
    const int count = facecap::ContractionCount(f->model.muscles);
    const std::vector<Eigen::Vector3d> neutral =
        deformer.DeformMarkers(Eigen::VectorXd::Zero(count), facecap::DeformMode::kSequential);
    const std::vector<std::string>& names = facecap::ExpressionNames();
    for (size_t e = 0; e + 1 < names.size(); ++e) {
      const Eigen::VectorXd from = facecap::NamedExpression(f->model.muscles, names[e]);
      const Eigen::VectorXd to = facecap::NamedExpression(f->model.muscles, names[e + 1]);
      for (int k = 0; k < 30; ++k) {
        const Eigen::VectorXd c = from + (to - from) * (k / 30.0);
        const std::vector<Eigen::Vector3d> moved =
            deformer.DeformMarkers(c, facecap::DeformMode::kSequential);
        std::vector<Eigen::Vector3d>& d = f->displacements.emplace_back();
        for (size_t m = 0; m < moved.size(); ++m) d.push_back(moved[m] - neutral[m]);
      }
    }
    return f;
  }();
  return *frames;
}

void Solve(benchmark::State& state, facecap::DeformMode deformation) {
  const Frames& frames = BenchFrames();
  facecap::ExpressionSolverOptions options;
  options.deformation = deformation;
  const facecap::ExpressionSolver solver(frames.model, options);
  const int markers = solver.marker_count();
  const std::unique_ptr<bool[]> seen(new bool[markers]);
  for (int m = 0; m < markers; ++m) seen[m] = true;
  std::optional<facecap::ExpressionFrame> previous;
  size_t frame = 0;
  long steps = 0;
  for (auto _ : state) {
    const facecap::ExpressionFrame result =
        solver.Solve(frames.displacements[frame++ % frames.displacements.size()],
                     {seen.get(), size_t(markers)}, {}, previous ? &*previous : nullptr);
    steps += result.sequential_steps;
    previous = result;
    benchmark::DoNotOptimize(result.contractions.data());
  }
  state.counters["sequential_steps"] =
      benchmark::Counter(static_cast<double>(steps) / static_cast<double>(state.iterations()));
}

void BM_LinearSolveBaseline(benchmark::State& state) { Solve(state, facecap::DeformMode::kLinear); }
BENCHMARK(BM_LinearSolveBaseline)->Unit(benchmark::kMicrosecond);

void BM_SequentialFit(benchmark::State& state) { Solve(state, facecap::DeformMode::kSequential); }
BENCHMARK(BM_SequentialFit)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
