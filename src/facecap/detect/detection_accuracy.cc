#include "facecap/detect/detection_accuracy.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "facecap/util/error.h"

namespace facecap {

void DetectionAccuracyOptions::Check() const {
  if (!(match_radius_px > 0) || !std::isfinite(match_radius_px))
    throw BadInput("detection accuracy options: field 'match_radius_px'", "must be > 0");
  if (!(full_visible_fraction > 0 && full_visible_fraction <= 1))
    throw BadInput("detection accuracy options: field 'full_visible_fraction'",
                   "must be in (0, 1]");
  const std::vector<double>& edges = view_angle_edges_deg;
  if (edges.size() < 2 || edges.front() != 0 || !std::is_sorted(edges.begin(), edges.end()) ||
      std::adjacent_find(edges.begin(), edges.end()) != edges.end())
    throw BadInput("detection accuracy options: field 'view_angle_edges_deg'",
                   "must be at least two increasing angles, the first 0");
}

int ViewAngleBand(std::span<const double> edges_deg, double angle_deg) {
  const auto above = std::upper_bound(edges_deg.begin(), edges_deg.end(), angle_deg);
  return std::clamp(static_cast<int>(above - edges_deg.begin()) - 1, 0,
                    static_cast<int>(edges_deg.size()) - 2);
}

std::string DetectionAccuracy::ToJson() const {
  std::ostringstream out;
  out.precision(6);
  out << "{\"images\": " << images << ", \"visible\": " << visible
      << ", \"visible_found\": " << visible_found << ", \"recall\": " << recall
      << ", \"recall_by_view_angle\": [";
  for (size_t b = 0; b < recall_by_view_angle.size(); ++b) {
    const ViewAngleRecall& band = recall_by_view_angle[b];
    out << (b > 0 ? ", " : "") << "{\"from_deg\": " << band.from_deg
        << ", \"to_deg\": " << band.to_deg << ", \"visible\": " << band.visible
        << ", \"found\": " << band.found << ", \"recall\": " << band.recall << "}";
  }
  out << "], \"full_matched\": " << full_matched << ", \"full_rms_px\": " << full_rms_px
      << ", \"full_max_px\": " << full_max_px << ", \"partial_matched\": " << partial_matched
      << ", \"partial_rms_px\": " << partial_rms_px << ", \"partial_max_px\": " << partial_max_px
      << ", \"detections\": " << detections << ", \"false_detections\": " << false_detections
      << ", \"false_per_image\": " << false_per_image << "}";
  return out.str();
}

DetectionAccuracyEvaluator::DetectionAccuracyEvaluator(DetectionAccuracyOptions options)
    : options_(options) {
  options_.Check();
  const std::vector<double>& edges = options_.view_angle_edges_deg;
  for (size_t b = 0; b + 1 < edges.size(); ++b) {
    sums_.recall_by_view_angle.push_back({edges[b], edges[b + 1], 0, 0, 0});
  }
}

void DetectionAccuracyEvaluator::AddImage(const std::vector<TruthProjection>& truth,
                                          const std::vector<DetectedPoint>& detections) {
  // Every pair within the radius, nearest first; a pair is taken when neither side is taken yet.
  // The images hold tens of markers: the quadratic pairing costs nothing next to detection.
  struct Pair {
    double distance2;
    int truth, detection;
  };
  std::vector<Pair> pairs;
  const double radius2 = options_.match_radius_px * options_.match_radius_px;
  for (int t = 0; t < static_cast<int>(truth.size()); ++t) {
    if (!(truth[t].visible_fraction > 0)) continue;
    for (int d = 0; d < static_cast<int>(detections.size()); ++d) {
      const double dx = detections[d].x_px - truth[t].u_px, dy = detections[d].y_px - truth[t].v_px;
      const double distance2 = dx * dx + dy * dy;
      if (distance2 <= radius2) pairs.push_back({distance2, t, d});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    if (a.distance2 != b.distance2) return a.distance2 < b.distance2;
    return a.truth != b.truth ? a.truth < b.truth : a.detection < b.detection;
  });
  std::vector<char> truth_taken(truth.size(), 0), detection_taken(detections.size(), 0);
  int matched = 0;
  for (const Pair& pair : pairs) {
    if (truth_taken[pair.truth] || detection_taken[pair.detection]) continue;
    truth_taken[pair.truth] = detection_taken[pair.detection] = 1;
    ++matched;
    // Centroid errors of the markers the truth calls visible only: a disc seen nearly edge on
    // may be matched (it is no false detection) but is not a disc to measure.
    if (!truth[pair.truth].visible) continue;
    const double error = std::sqrt(pair.distance2);
    if (truth[pair.truth].visible_fraction >= options_.full_visible_fraction) {
      ++sums_.full_matched;
      full_squared_ += pair.distance2;
      sums_.full_max_px = std::max(sums_.full_max_px, error);
    } else {
      ++sums_.partial_matched;
      partial_squared_ += pair.distance2;
      sums_.partial_max_px = std::max(sums_.partial_max_px, error);
    }
  }
  const std::vector<double>& edges = options_.view_angle_edges_deg;
  for (size_t t = 0; t < truth.size(); ++t) {
    if (!truth[t].visible) continue;
    ++sums_.visible;
    if (truth_taken[t]) ++sums_.visible_found;
    const int band = ViewAngleBand(edges, truth[t].view_angle_deg);
    ++sums_.recall_by_view_angle[band].visible;
    if (truth_taken[t]) ++sums_.recall_by_view_angle[band].found;
  }
  ++sums_.images;
  sums_.detections += static_cast<int>(detections.size());
  sums_.false_detections += static_cast<int>(detections.size()) - matched;
}

DetectionAccuracy DetectionAccuracyEvaluator::Result() const {
  DetectionAccuracy result = sums_;
  result.recall =
      result.visible > 0 ? static_cast<double>(result.visible_found) / result.visible : 1;
  for (ViewAngleRecall& band : result.recall_by_view_angle) {
    band.recall = band.visible > 0 ? static_cast<double>(band.found) / band.visible : 1;
  }
  if (result.full_matched > 0) result.full_rms_px = std::sqrt(full_squared_ / result.full_matched);
  if (result.partial_matched > 0)
    result.partial_rms_px = std::sqrt(partial_squared_ / result.partial_matched);
  if (result.images > 0)
    result.false_per_image = static_cast<double>(result.false_detections) / result.images;
  return result;
}

}  // namespace facecap
