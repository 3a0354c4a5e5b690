#pragma once

// The images the detector's speed is measured on (bench/detect_bench.cc, facecap bench detect):
// frames of a simulated take when given, else synthetic marker images; with the search windows
// of the tracking stage around each marker.

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "facecap/detect/marker_detector.h"

namespace facecap {

struct DetectBenchScene {
  std::string source;  // "synthetic" or where the frames came from.
  std::vector<cv::Mat> images;
  std::vector<std::vector<SearchWindow>> windows;  // Per image.
};

// `image_count` synthetic images of `width` x `height` with `marker_count` discs of 9 px
// diameter (SyntheticImageOptions defaults), and one window of `window_radius_px` per marker,
// centred 1-2 px off the marker (as a prediction would be).
DetectBenchScene MakeSyntheticBenchScene(int width, int height, int marker_count, int image_count,
                                         double window_radius_px);

// The given frames, with windows around the markers the full-frame detector finds in each (at
// most `max_windows` per image, 1-2 px off, as above).
DetectBenchScene MakeBenchSceneFromFrames(std::string source, std::vector<cv::Mat> frames,
                                          double window_radius_px, int max_windows);

}  // namespace facecap
