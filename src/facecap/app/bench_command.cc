// facecap bench: speed measurements printed as one JSON object, side by side with their
// baselines in the same run. `facecap bench detect`: marker extraction (issue 5, item 5).

#include <time.h>

#include <algorithm>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "facecap/app/commands.h"
#include "facecap/detect/detect_bench_scene.h"
#include "facecap/detect/marker_detector.h"
#include "facecap/detect/opencv_baseline.h"
#include "facecap/face/face_model.h"
#include "facecap/io/take_reader.h"
#include "facecap/pipeline/parallel_for.h"
#include "facecap/pipeline/pipeline_speed.h"
#include "facecap/util/error.h"

namespace facecap::app {
namespace {

double ThreadCpuSeconds() {
  timespec now;
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return now.tv_sec + 1e-9 * now.tv_nsec;
}

// Milliseconds of this thread's CPU time per image over a batch of at least `batch_s`, cycling
// through the scene's images from `*next`. CPU time rather than wall time because the machine
// may be shared; everything runs on this one thread.
double BatchMillisecondsPerImage(const DetectBenchScene& scene, double batch_s, size_t* next,
                                 const std::function<size_t(size_t)>& run) {
  const double start = ThreadCpuSeconds();
  int calls = 0;
  double elapsed = 0;
  do {
    run(*next);
    *next = (*next + 1) % scene.images.size();
    ++calls;
    elapsed = ThreadCpuSeconds() - start;
  } while (elapsed < batch_s);
  return 1e3 * elapsed / calls;
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

void MeasureScene(const DetectBenchScene& scene, const std::string& suffix, double batch_s,
                  nlohmann::ordered_json& out) {
  MarkerDetector detector;
  const MarkerDetectorOptions& options = detector.options();
  OpenCvComposedDetector baseline(options.gradient_threshold, options.min_area_px,
                                  options.max_area_px);
  OpenCvSimpleBlobDetector simple_blob(options.min_area_px, options.max_area_px);
  size_t markers = 0, windows = 0;
  for (size_t i = 0; i < scene.images.size(); ++i) {
    markers += detector.Detect(scene.images[i]).detections.size();
    windows += scene.windows[i].size();
  }
  const std::vector<std::function<size_t(size_t)>> methods = {
      [&](size_t i) { return detector.Detect(scene.images[i]).detections.size(); },
      [&](size_t i) {
        return detector.DetectInWindows(scene.images[i], scene.windows[i]).detections.size();
      },
      [&](size_t i) { return static_cast<size_t>(baseline.Detect(scene.images[i])); },
      [&](size_t i) { return static_cast<size_t>(simple_blob.Detect(scene.images[i])); }};
  // Five rounds of one batch of each method, and each method's median batch: the methods
  // interleaved, so that a shared machine's changing speed weighs on all of them alike and
  // the ratios hold.
  std::vector<std::vector<double>> batches(methods.size());
  std::vector<size_t> next(methods.size(), 0);
  for (const auto& run : methods) {
    for (size_t i = 0; i < scene.images.size(); ++i) run(i);  // Warm the buffers up.
  }
  for (int round = 0; round < 5; ++round) {
    for (size_t m = 0; m < methods.size(); ++m) {
      batches[m].push_back(BatchMillisecondsPerImage(scene, batch_s, &next[m], methods[m]));
    }
  }
  const double ours = Median(batches[0]), window = Median(batches[1]), base = Median(batches[2]),
               blob = Median(batches[3]);
  out["ours_ms" + suffix] = ours;
  out["window_ms" + suffix] = window;
  out["baseline_ms" + suffix] = base;
  out["simpleblob_ms" + suffix] = blob;
  out["ours_over_baseline" + suffix] = ours / base;
  out["window_over_baseline" + suffix] = window / base;
  out["simpleblob_over_baseline" + suffix] = blob / base;
  out["markers_per_image" + suffix] = static_cast<double>(markers) / scene.images.size();
  out["windows_per_image" + suffix] = static_cast<double>(windows) / scene.images.size();
  out["image_size" + suffix] =
      std::to_string(scene.images[0].cols) + "x" + std::to_string(scene.images[0].rows);
  out["source" + suffix] = scene.source;
}

// facecap bench [pipeline]: the whole per-frame pipeline on the standard take rendered into
// memory, single-threaded and with the cameras in parallel (issue 9 item 8).
void RunPipelineBench(int frames, double seconds) {
  cv::setNumThreads(1);
  const FaceModel model = DefaultFaceModel();
  const InMemoryTake take = RenderStandardTake(model, frames);
  const auto stages = [](const PipelineSpeed& speed) {
    const StageTimes& t = speed.seconds_per_frame_set;
    return nlohmann::ordered_json{{"detect_us", 1e6 * t.detect_s},
                                  {"reconstruct_us", 1e6 * t.reconstruct_s},
                                  {"track_us", 1e6 * t.track_s},
                                  {"solve_us", 1e6 * t.solve_s}};
  };
  PipelineOptions single;
  const PipelineSpeed one = MeasurePipelineSpeed(take, model, single, seconds);
  PipelineOptions parallel = single;
  parallel.threads = ThreadsForTasks(static_cast<int>(take.rig.cameras.size()));
  const PipelineSpeed many = MeasurePipelineSpeed(take, model, parallel, seconds);
  PipelineOptions full = single;
  full.window_mode = false;
  const PipelineSpeed whole = MeasurePipelineSpeed(take, model, full, seconds);
  nlohmann::ordered_json out;
  out["take"] = "standard (simulated in memory)";
  out["cameras"] = take.rig.cameras.size();
  out["image_size"] = std::to_string(take.rig.cameras[0].image_width) + "x" +
                      std::to_string(take.rig.cameras[0].image_height);
  out["frame_sets"] = frames;
  out["timing"] = "wall time, frame-sets processed over passes of the take from its first frame";
  out["frame_sets_per_s"] = one.frame_sets_per_s;
  out["frame_sets_per_s_parallel"] = many.frame_sets_per_s;
  out["parallel_threads"] = parallel.threads;
  out["frame_sets_per_s_full_frame_every_frame"] = whole.frame_sets_per_s;
  out["window_mode_over_full_frame"] = one.frame_sets_per_s / whole.frame_sets_per_s;
  out["full_frame_share"] = static_cast<double>(one.full_frame_sets) / one.frame_sets;
  out["stages_per_frame_set"] = stages(one);
  out["stages_per_frame_set_parallel"] = stages(many);
  out["stages_per_frame_set_full_frame"] = stages(whole);
  std::cout << out.dump(2) << "\n";
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Measure facecap's speed against baselines.");
  bench->require_subcommand(0, 1);
  struct PipelineArguments {
    int frames = 120;
    double seconds = 2.0;
  };
  auto pipeline_args = std::make_shared<PipelineArguments>();
  CLI::App* pipeline = bench->add_subcommand(
      "pipeline",
      "The whole pipeline (detect, reconstruct, track, solve) on the standard take rendered "
      "into memory: frame-sets/s single-threaded and with the cameras in parallel, and the time "
      "per stage; one JSON object. The default of facecap bench.");
  pipeline->add_option("--frames", pipeline_args->frames, "frame-sets rendered")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  pipeline->add_option("--seconds", pipeline_args->seconds, "wall seconds per measurement")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  pipeline->callback(
      [pipeline_args] { RunPipelineBench(pipeline_args->frames, pipeline_args->seconds); });
  bench->callback([bench, pipeline_args] {
    if (bench->get_subcommands().empty()) {
      RunPipelineBench(pipeline_args->frames, pipeline_args->seconds);
    }
  });

  CLI::App* detect = bench->add_subcommand(
      "detect",
      "Marker extraction, single thread (OpenCV too): full frame and 60 search windows of "
      "radius 12 px against the OpenCV composition of the same steps and SimpleBlobDetector, "
      "on 640x480 and 1920x1080 images; prints one JSON object (times in ms per image).");
  auto take = std::make_shared<std::string>();
  auto batch_s = std::make_shared<double>(0.2);
  detect->add_option("--take", *take,
                     "a take folder: its camera 0 frames replace the synthetic 640x480 images");
  detect
      ->add_option("--batch-seconds", *batch_s,
                   "CPU seconds per timing batch (5 rounds of a batch of each method)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  detect->callback([take, batch_s] {
    cv::setNumThreads(1);
    constexpr int kMarkers = 60;
    constexpr double kWindowRadiusPx = 12;
    nlohmann::ordered_json out;
    out["threads"] = 1;
    out["timing"] = "thread CPU time per image, median of 5 rounds of one batch of each method";
    DetectBenchScene vga;
    if (!take->empty()) {
      TakeReader reader(*take);
      std::vector<cv::Mat> frames;
      const int count = std::min(reader.frame_count(), 8);
      const int step = std::max(1, reader.frame_count() / std::max(count, 1));
      for (int f = 0; f < count; ++f) frames.push_back(reader.source(0).Read(f * step));
      if (frames.empty())
        throw BadInput(*take, "the take has no frames", "simulate or record a take first");
      vga = MakeBenchSceneFromFrames(*take + " (camera 0)", std::move(frames), kWindowRadiusPx,
                                     kMarkers);
    } else {
      vga = MakeSyntheticBenchScene(640, 480, kMarkers, 4, kWindowRadiusPx);
    }
    MeasureScene(vga, "", *batch_s, out);
    MeasureScene(MakeSyntheticBenchScene(1920, 1080, kMarkers, 4, kWindowRadiusPx), "_1080p",
                 *batch_s, out);
    std::cout << out.dump(2) << std::endl;
  });
}

}  // namespace facecap::app
