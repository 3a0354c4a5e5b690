#pragma once

// A straightforward, slow implementation of the marker detector's full-frame definition (see
// marker_detector.h), written for clarity: per-pixel Sobel, explicit closing, breadth-first
// flood fills for the interior fill and the labelling, brute-force distances, Eigen for the plane
// fit and the moments. Built for the tests only, which check the fast detector against it. The
// centre's refinement on the rim is the library's own (FitRimEllipseCentre, tested on its own
// against exact ellipses): it reads only the grey image and the centroid and moments found here.

#include <opencv2/core/mat.hpp>
#include <vector>

#include "facecap/detect/marker_detector.h"

namespace facecap {

// `grey`: 8-bit, one channel. Detections sorted by y then x; no candidate cap.
std::vector<MarkerDetection> ReferenceDetectMarkers(const cv::Mat& grey,
                                                    const MarkerDetectorOptions& options);

}  // namespace facecap
