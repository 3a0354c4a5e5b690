#pragma once

// The debug tables of `facecap track --debug` (issue 7): every frame's detections and its
// unlabelled 3-D points, so that a reconstruction can be inspected and held against truth.
//   detections.csv  frame,camera,x_px,y_px,area_px,roundness   (the marker-extraction columns)
//   points3d.csv    frame,point,x_mm,y_mm,z_mm,cameras,reproj_px
// Rig frame, millimetres; `cameras` lists the cameras of a point's views in increasing order,
// separated by ';' (e.g. "0;1;2"). Both are written atomically (io/csv.h): nothing is left
// behind unless Close() is reached.

#include <filesystem>
#include <span>

#include "facecap/detect/marker_detector.h"
#include "facecap/io/csv.h"
#include "facecap/recon/reconstruction.h"

namespace facecap {

class DetectionsCsvWriter {
 public:
  explicit DetectionsCsvWriter(const std::filesystem::path& path);
  void AddImage(int frame, int camera, std::span<const MarkerDetection> detections);
  void Close() { csv_.Close(); }

 private:
  CsvWriter csv_;
};

class Points3dCsvWriter {
 public:
  explicit Points3dCsvWriter(const std::filesystem::path& path);
  // Points numbered 0, 1, ... in the order of `reconstruction.points`.
  void AddFrame(int frame, const FrameReconstruction& reconstruction);
  void Close() { csv_.Close(); }

 private:
  CsvWriter csv_;
};

// "0;1;2": the cameras of a point's views, increasing.
std::string CameraListOf(std::span<const ViewRef> views);

}  // namespace facecap
