// Undistorting detections: facecap's Newton iteration against OpenCV's cv::undistortPoints
// (the baseline), on the same 1000 pixels spread over a 640x480 image with k1 = -0.3.

#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "facecap/camera/camera.h"

namespace {

facecap::Camera BenchCamera() {
  facecap::Camera camera;
  camera.name = "bench";
  camera.image_width = 640;
  camera.image_height = 480;
  camera.fx = camera.fy = 600;
  camera.cx = 319.5;
  camera.cy = 239.5;
  camera.distortion = {-0.3, 0.1, 0.001, -0.001, 0.0};
  return camera;
}

std::vector<cv::Point2d> BenchPixels() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479);
  std::vector<cv::Point2d> pixels(1000);
  for (cv::Point2d& pixel : pixels) pixel = {u(rng), v(rng)};
  return pixels;
}

void BM_FacecapUndistort(benchmark::State& state) {
  const facecap::Camera camera = BenchCamera();
  const std::vector<cv::Point2d> pixels = BenchPixels();
  for (auto _ : state) {
    for (const cv::Point2d& pixel : pixels) {
      benchmark::DoNotOptimize(camera.PixelToNormalized(Eigen::Vector2d(pixel.x, pixel.y)));
    }
  }
  state.SetItemsProcessed(state.iterations() * pixels.size());
}
BENCHMARK(BM_FacecapUndistort);

void BM_OpenCvUndistortPointsBaseline(benchmark::State& state) {
  const facecap::Camera camera = BenchCamera();
  const std::vector<cv::Point2d> pixels = BenchPixels();
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const std::array<double, 5> d = camera.distortion.ToArray();
  const cv::Mat dist(1, 5, CV_64F, const_cast<double*>(d.data()));
  std::vector<cv::Point2d> undistorted;
  for (auto _ : state) {
    cv::undistortPoints(pixels, undistorted, k, dist);
    benchmark::DoNotOptimize(undistorted.data());
  }
  state.SetItemsProcessed(state.iterations() * pixels.size());
}
BENCHMARK(BM_OpenCvUndistortPointsBaseline);

}  // namespace

BENCHMARK_MAIN();
