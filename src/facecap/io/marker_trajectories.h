#pragma once

// Labelled 3-D marker trajectories: what markers.csv, markers.c3d and markers.trc hold, and what
// `facecap solve` reads from another capture system. Positions are in millimetres in the frame
// the file names (the rig frame for facecap's outputs).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace facecap {

// How a marker's position in a frame was obtained (markers.csv's `status`).
enum class MarkerStatus {
  kMeasured,   // Triangulated from detections.
  kRecovered,  // Found by the knowledge-based recovery (paper section 4.3).
  kFilled,     // Interpolated across a short gap, and flagged as such.
};

struct MarkerSample {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  // A marker not seen in a frame is missing, never invented (issue 8, gaps).
  bool valid = false;
  // Reconstruction residual in mm (C3D's residual word); 0 when not known.
  double residual_mm = 0;
  MarkerStatus status = MarkerStatus::kMeasured;
};

struct MarkerTrajectories {
  std::vector<std::string> labels;
  double rate_hz = 30;
  // samples[frame][marker], every row as long as labels.
  std::vector<std::vector<MarkerSample>> samples;

  int frame_count() const { return static_cast<int>(samples.size()); }
  int marker_count() const { return static_cast<int>(labels.size()); }
  // Throws facecap::Error (kBadInput) naming `source` when rows and labels disagree, a label is
  // empty or repeated, the rate is not positive, or a valid position is not finite.
  void Check(const std::string& source) const;
};

}  // namespace facecap
