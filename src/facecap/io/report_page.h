#pragma once

// report.html (issue 10): a self-contained page of plots over a result folder: detections per
// camera, reprojection error, head pose, the case per frame, muscle contractions, eye openness
// with the paper's status bands, marker trajectories, errors against truth when the take has
// truth/, and stills from face.mp4. It reads the folder's tables, so it serves `facecap track`
// and `facecap solve` alike.

#include <filesystem>
#include <string>
#include <vector>

namespace facecap {

struct ReportStill {
  int frame = 0;
  std::string caption;
};

struct ReportPageInput {
  std::string title;
  // Holds any of frames.csv, head_pose.csv, muscles.csv, eyes.csv, markers.csv, summary.json and
  // face.mp4; what is missing is left out of the report.
  std::filesystem::path result_dir;
  // The take's truth/ folder, or empty.
  std::filesystem::path truth_dir;
  // Frames of face.mp4 shown as stills (key events).
  std::vector<ReportStill> stills;
};

// Writes atomically to result_dir/report.html and returns its path.
std::filesystem::path WriteReportPage(const ReportPageInput& input);

}  // namespace facecap
