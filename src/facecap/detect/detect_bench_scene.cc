#include "facecap/detect/detect_bench_scene.h"

#include <cmath>
#include <random>

#include "facecap/detect/synthetic_markers.h"

namespace facecap {
namespace {

SearchWindow NearBy(double x_px, double y_px, double radius_px, std::mt19937& rng) {
  std::uniform_real_distribution<double> offset(1.0, 2.0), angle(0.0, 2 * M_PI);
  const double r = offset(rng), a = angle(rng);
  return {x_px + r * std::cos(a), y_px + r * std::sin(a), radius_px};
}

}  // namespace

DetectBenchScene MakeSyntheticBenchScene(int width, int height, int marker_count, int image_count,
                                         double window_radius_px) {
  DetectBenchScene scene;
  scene.source = "synthetic";
  std::mt19937 rng(17);
  for (int i = 0; i < image_count; ++i) {
    SyntheticImageOptions options;
    options.width = width;
    options.height = height;
    options.seed = 100 + i;
    const std::vector<SyntheticMarker> markers = ScatterSyntheticMarkers(
        marker_count, width, height, 4.5, 20.0, 12.0, 0.3, static_cast<uint32_t>(200 + i));
    scene.images.push_back(RenderSyntheticMarkers(options, markers));
    std::vector<SearchWindow> windows;
    for (const SyntheticMarker& marker : markers)
      windows.push_back(NearBy(marker.x_px, marker.y_px, window_radius_px, rng));
    scene.windows.push_back(windows);
  }
  return scene;
}

DetectBenchScene MakeBenchSceneFromFrames(std::string source, std::vector<cv::Mat> frames,
                                          double window_radius_px, int max_windows) {
  DetectBenchScene scene;
  scene.source = std::move(source);
  std::mt19937 rng(17);
  MarkerDetector detector;
  for (cv::Mat& frame : frames) {
    std::vector<SearchWindow> windows;
    for (const MarkerDetection& d : detector.Detect(frame).detections) {
      if (static_cast<int>(windows.size()) == max_windows) break;
      windows.push_back(NearBy(d.x_px, d.y_px, window_radius_px, rng));
    }
    scene.windows.push_back(windows);
    scene.images.push_back(std::move(frame));
  }
  return scene;
}

}  // namespace facecap
