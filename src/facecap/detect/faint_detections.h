#pragma once

// Markers told apart from lit skin by their brightness (issue 5 item 4; paper 3.2's grey-level
// check, made relative to the take's own markers so that it follows the exposure). Lit skin
// beside an eye or on a lip makes round regions 35-60 grey levels above the skin around them,
// which the contrast check alone keeps, as it keeps a marker seen at 70 deg from face on. But
// a retro-reflective marker at that angle is still nearly as bright as one face on, while lit
// skin is only as bright as skin: a detection both fainter and weaker than the take's markers
// is rejected (MarkerDetectorOptions::faint_grey, weak_contrast).
//
// Standard take, one frame in five: the markers' grey at the centroid has its median at 196,
// lit skin at 116; their contrast 103 and 45. The rule below rejects 75% of the false
// detections for 0.3% of the markers seen within 70 deg.

#include <span>

#include "facecap/detect/marker_detector.h"

namespace facecap {

// The rule of MarkerDetectorOptions::faint_grey and weak_contrast.
bool IsFaintAndWeak(const MarkerDetection& detection, const MarkerDetectorOptions& options);

// Sets options->faint_grey and weak_contrast from the detections of a frame in which markers
// are most of what is found (a take's first frame: the face neutral and turned to the
// cameras): faint is kFaintShare of the way from black (white, for dark markers) to the
// median detection's grey, weak is kWeakShare of the median contrast. Leaves the options as
// they are when there are fewer than kMinDetections detections.
void CalibrateFaintWeak(std::span<const MarkerDetection> detections,
                        MarkerDetectorOptions* options);

inline constexpr double kFaintShare = 0.66;
inline constexpr double kWeakShare = 0.58;
inline constexpr int kMinDetections = 8;

}  // namespace facecap
