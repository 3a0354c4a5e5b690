#pragma once

// Detections held against the truth of a simulated take (issue 5, item 4): recall of the markers
// the truth marks visible, overall and by how far from face on each is seen, centroid error of
// the fully and of the partly visible ones apart, and false detections per image. Per image, each
// detection is matched to the nearest truth projection within match_radius_px, one to one (pairs
// taken nearest first).

#include <span>
#include <string>
#include <vector>

namespace facecap {

// One marker in one image, as truth/visibility.csv of a simulated take gives it.
struct TruthProjection {
  double u_px = 0;  // Projected disc centre (with distortion), pixel centres at integers.
  double v_px = 0;
  double visible_fraction = 0;  // Share of the disc's area seen, in [0, 1].
  bool visible = false;         // The truth's own flag (at least half seen).
  double view_angle_deg = 0;    // Between the disc's normal and the line of sight: 0 face on.
};

struct DetectedPoint {
  double x_px = 0;
  double y_px = 0;
};

struct DetectionAccuracyOptions {
  // A detection farther than this from every truth projection is false.
  double match_radius_px = 3.0;
  // Markers seen at least this much count as fully visible for the centroid error; the others
  // (their centroid is of the part seen, not of the disc) are reported apart.
  double full_visible_fraction = 0.95;
  // The recall is also given per band of view angle between these edges (increasing, from 0):
  // a disc seen slanted by the angle is cos(angle) as wide as it is long, and the truth calls
  // markers visible up to 70 deg.
  std::vector<double> view_angle_edges_deg = {0, 30, 45, 60, 90};

  // Throws facecap::Error (kBadInput) naming the field when a value is out of range.
  void Check() const;
};

// The band of `angle_deg` among increasing `edges_deg` (the first 0): b where edges_deg[b] <=
// angle_deg < edges_deg[b + 1], the last band taking the angles beyond.
int ViewAngleBand(std::span<const double> edges_deg, double angle_deg);

// The recall over the visible markers seen between two view angles, [from_deg, to_deg).
struct ViewAngleRecall {
  double from_deg = 0;
  double to_deg = 0;
  int visible = 0;
  int found = 0;
  double recall = 0;  // found / visible (1 when there are none).
};

struct DetectionAccuracy {
  int images = 0;
  int visible = 0;        // Truth projections flagged visible.
  int visible_found = 0;  // ... of them matched by a detection.
  double recall = 0;      // visible_found / visible (1 when there are none).
  // One per band of DetectionAccuracyOptions::view_angle_edges_deg.
  std::vector<ViewAngleRecall> recall_by_view_angle;
  int full_matched = 0;  // Matched visible markers with visible_fraction >= full_visible_fraction.
  double full_rms_px = 0;  // RMS of |detection - truth| over them.
  double full_max_px = 0;
  int partial_matched = 0;  // Matched visible markers seen less than that.
  double partial_rms_px = 0;
  double partial_max_px = 0;
  int detections = 0;
  int false_detections = 0;  // Detections matched to no seen marker.
  double false_per_image = 0;

  // One JSON object of the fields above.
  std::string ToJson() const;
};

// Accumulates images one at a time (a take's frames and cameras), so that a whole take need not
// be held in memory.
class DetectionAccuracyEvaluator {
 public:
  explicit DetectionAccuracyEvaluator(DetectionAccuracyOptions options = {});

  // The truth of one image (every marker, hidden ones included) and what was detected in it.
  // Hidden markers (visible_fraction 0) are matched by nothing.
  void AddImage(const std::vector<TruthProjection>& truth,
                const std::vector<DetectedPoint>& detections);

  DetectionAccuracy Result() const;

 private:
  DetectionAccuracyOptions options_;
  DetectionAccuracy sums_;
  double full_squared_ = 0, partial_squared_ = 0;
};

}  // namespace facecap
