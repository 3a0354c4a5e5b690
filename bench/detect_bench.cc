// Marker extraction (issue 5, item 5), single thread, side by side in one run: facecap's
// full-frame detector and its window mode (60 windows of radius 12 px) against the OpenCV
// composition of the paper's steps (the baseline) and cv::SimpleBlobDetector, on 640x480 and
// 1920x1080 images. OpenCV runs single-threaded too (cv::setNumThreads(1)). The images are frames
// of camera 0 of the take in $FACECAP_BENCH_TAKE (640x480 only: a take has one size), else
// synthetic images with 60 markers. Ratios to the baseline (of CPU time: the machine may be
// shared) are printed at the end.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <opencv2/core/utility.hpp>

#include "facecap/detect/detect_bench_scene.h"
#include "facecap/detect/marker_detector.h"
#include "facecap/detect/opencv_baseline.h"
#include "facecap/io/take_reader.h"

namespace facecap {
namespace {

constexpr int kMarkers = 60;
constexpr double kWindowRadiusPx = 12;

const DetectBenchScene& Scene(int width, int height) {
  static std::map<std::pair<int, int>, DetectBenchScene> scenes;
  auto it = scenes.find({width, height});
  if (it != scenes.end()) return it->second;
  DetectBenchScene scene;
  const char* take = std::getenv("FACECAP_BENCH_TAKE");
  if (take != nullptr && width == 640) {
    TakeReader reader(take);
    std::vector<cv::Mat> frames;
    for (int f = 0; f < std::min(reader.frame_count(), 8); ++f)
      frames.push_back(reader.source(0).Read(f * std::max(1, reader.frame_count() / 8)));
    scene = MakeBenchSceneFromFrames(take, std::move(frames), kWindowRadiusPx, kMarkers);
  } else {
    scene = MakeSyntheticBenchScene(width, height, kMarkers, 4, kWindowRadiusPx);
  }
  return scenes.emplace(std::make_pair(width, height), std::move(scene)).first->second;
}

void RunFullFrame(benchmark::State& state, const MarkerDetectorOptions& options) {
  const DetectBenchScene& scene = Scene(state.range(0), state.range(1));
  MarkerDetector detector(options);
  size_t i = 0, found = 0;
  for (auto _ : state) {
    found += detector.Detect(scene.images[i]).detections.size();
    i = (i + 1) % scene.images.size();
  }
  state.counters["markers"] = benchmark::Counter(found, benchmark::Counter::kAvgIterations);
}

void BM_FacecapFullFrame(benchmark::State& state) { RunFullFrame(state, {}); }

// The same without the centre's refinement on the rim (MarkerDetectorOptions::rim_fit): what
// that refinement costs.
void BM_FacecapFullFrameWithoutRimFit(benchmark::State& state) {
  MarkerDetectorOptions options;
  options.rim_fit = false;
  RunFullFrame(state, options);
}

void BM_FacecapWindows(benchmark::State& state) {
  const DetectBenchScene& scene = Scene(state.range(0), state.range(1));
  MarkerDetector detector;
  size_t i = 0, found = 0;
  for (auto _ : state) {
    found += detector.DetectInWindows(scene.images[i], scene.windows[i]).detections.size();
    i = (i + 1) % scene.images.size();
  }
  state.counters["markers"] = benchmark::Counter(found, benchmark::Counter::kAvgIterations);
}

void BM_OpenCvComposedBaseline(benchmark::State& state) {
  const DetectBenchScene& scene = Scene(state.range(0), state.range(1));
  const MarkerDetectorOptions defaults;
  OpenCvComposedDetector detector(defaults.gradient_threshold, defaults.min_area_px,
                                  defaults.max_area_px);
  size_t i = 0, found = 0;
  for (auto _ : state) {
    found += detector.Detect(scene.images[i]);
    i = (i + 1) % scene.images.size();
  }
  state.counters["regions"] = benchmark::Counter(found, benchmark::Counter::kAvgIterations);
}

void BM_OpenCvSimpleBlobDetector(benchmark::State& state) {
  const DetectBenchScene& scene = Scene(state.range(0), state.range(1));
  const MarkerDetectorOptions defaults;
  OpenCvSimpleBlobDetector detector(defaults.min_area_px, defaults.max_area_px);
  size_t i = 0, found = 0;
  for (auto _ : state) {
    found += detector.Detect(scene.images[i]);
    i = (i + 1) % scene.images.size();
  }
  state.counters["markers"] = benchmark::Counter(found, benchmark::Counter::kAvgIterations);
}

#define FACECAP_DETECT_BENCH(function) \
  BENCHMARK(function)->Args({640, 480})->Args({1920, 1080})->Unit(benchmark::kMillisecond)
FACECAP_DETECT_BENCH(BM_FacecapFullFrame);
FACECAP_DETECT_BENCH(BM_FacecapFullFrameWithoutRimFit);
FACECAP_DETECT_BENCH(BM_FacecapWindows);
FACECAP_DETECT_BENCH(BM_OpenCvComposedBaseline);
FACECAP_DETECT_BENCH(BM_OpenCvSimpleBlobDetector);
#undef FACECAP_DETECT_BENCH

// Prints as usual and keeps each run's time per image, for the ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs)
      if (!run.error_occurred) times_[run.benchmark_name()] = run.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
  void PrintRatios() const {
    for (const char* size : {"640/480", "1920/1080"}) {
      const auto time = [&](const std::string& name) {
        const auto it = times_.find(name + "/" + size);
        return it == times_.end() ? 0.0 : it->second;
      };
      const double baseline = time("BM_OpenCvComposedBaseline");
      if (baseline <= 0) continue;
      std::cout << size << ": full frame / baseline = " << time("BM_FacecapFullFrame") / baseline
                << " (target <= 0.25), windows / baseline = "
                << time("BM_FacecapWindows") / baseline
                << " (target <= 0.05), SimpleBlobDetector / baseline = "
                << time("BM_OpenCvSimpleBlobDetector") / baseline
                << ", full frame without the rim fit / baseline = "
                << time("BM_FacecapFullFrameWithoutRimFit") / baseline << "\n";
    }
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace
}  // namespace facecap

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  facecap::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
