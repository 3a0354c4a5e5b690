#include "facecap/track/tracker.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <utility>

#include "facecap/geometry/horn_alignment.h"
#include "facecap/geometry/robust_horn_alignment.h"
#include "facecap/geometry/rotation.h"
#include "facecap/track/feature_order.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// A single view's ray meets the plane facing out of the face at least this steeply (cosine) for
// its depth there to be trusted: 0.3 is 72 deg from the face's normal.
constexpr double kMinRayFacing = 0.3;

// The outcome of matching the points under one case's pose.
struct CaseOutcome {
  bool ok = false;
  std::string message;
  std::vector<int> point_of_marker;
  int match_count = 0;
  HornAlignment rigid_fit;
  // The pose is Horn's method on every matched marker (TrackerOptions::pose_from_all_matched).
  bool pose_from_all_matched = false;
};

std::vector<Eigen::Vector3d> PredictInRig(const Rigid3& rig_from_face,
                                          std::span<const Eigen::Vector3d> neutral_in_face,
                                          std::span<const Eigen::Vector3d> displacement_in_face) {
  std::vector<Eigen::Vector3d> predictions(neutral_in_face.size());
  for (size_t m = 0; m < neutral_in_face.size(); ++m) {
    predictions[m] = rig_from_face * (neutral_in_face[m] + displacement_in_face[m]);
  }
  return predictions;
}

constexpr int kNeighbours = 4;

}  // namespace

void RecoveryOptions::Check() const {
  const std::string where = "recovery options";
  if (!(candidate_radius_mm > 0)) throw BadInput(where + ": candidate_radius_mm", "must be > 0");
  if (!(min_lid_gap_share >= 0) || !std::isfinite(min_lid_gap_share)) {
    throw BadInput(where + ": min_lid_gap_share", "must be finite and >= 0");
  }
  if (!(canthus_radius_mm > 0)) throw BadInput(where + ": canthus_radius_mm", "must be > 0");
  if (!(single_view_lid_radius_mm >= 0))
    throw BadInput(where + ": single_view_lid_radius_mm", "must be >= 0");
  if (max_candidates < 2) throw BadInput(where + ": max_candidates", "must be >= 2");
  mouth.Check();
  mouth_winding.Check();
}

void TrackerOptions::Check() const {
  motion.Check();
  initial.Check();
  triangle.Check();
  statistic.Check();
  statistic_icp.Check();
  recovery.Check();
  lost_groups.Check();
  eye_status.Check();
  const std::string where = "tracker options";
  if (!(match_radius_mm > 0)) throw BadInput(where + ": match_radius_mm", "must be > 0");
  if (!(statistic_overlap_mm > 0) || !std::isfinite(statistic_overlap_mm)) {
    throw BadInput(where + ": statistic_overlap_mm", "must be finite and > 0");
  }
  if (!(distractor_radius_mm >= 0 && distractor_radius_mm < match_radius_mm)) {
    throw BadInput(where + ": distractor_radius_mm", "must be in [0, match_radius_mm) (0: off)");
  }
  if (!(min_match_fraction > 0 && min_match_fraction <= 1)) {
    throw BadInput(where + ": min_match_fraction", "must be in (0, 1]");
  }
  if (max_extrapolated_frames < 0) {
    throw BadInput(where + ": max_extrapolated_frames", "must be >= 0");
  }
  if (min_rigid_matches < 3) throw BadInput(where + ": min_rigid_matches", "must be >= 3");
  if (!(max_rigid_rms_mm > 0)) throw BadInput(where + ": max_rigid_rms_mm", "must be > 0");
  if (!(rigid_outlier_mm > 0)) throw BadInput(where + ": rigid_outlier_mm", "must be > 0");
  if (!(lone_point_max_turn_deg_per_s >= 0)) {
    throw BadInput(where + ": lone_point_max_turn_deg_per_s", "must be >= 0 (0: off)");
  }
  if (all_matched_min < min_rigid_matches) {
    throw BadInput(where + ": all_matched_min", "must be >= min_rigid_matches");
  }
}

std::string_view TrackedMarkerStateName(TrackedMarkerState state) {
  switch (state) {
    case TrackedMarkerState::kMissing:
      return "missing";
    case TrackedMarkerState::kMeasured:
      return "measured";
    case TrackedMarkerState::kRecovered:
      return "recovered";
    case TrackedMarkerState::kFilled:
      return "filled";
  }
  return "missing";
}

int TrackedFrame::CountState(TrackedMarkerState state) const {
  return static_cast<int>(std::count_if(markers.begin(), markers.end(),
                                        [&](const TrackedMarker& m) { return m.state == state; }));
}

Tracker::Tracker(MarkerTemplate layout, const TrackerOptions& options)
    : layout_(std::move(layout)), options_(options) {
  layout_.Check("marker template");
  options_.Check();
  neutral_in_face_ = layout_.NeutralPositions();
  rigid_ = layout_.RigidIndices();
  eyes_[0] = layout_.Eye(Side::kLeft);
  eyes_[1] = layout_.Eye(Side::kRight);
  mouth_ = layout_.MouthHexagon();
  if (mouth_) {
    std::array<Eigen::Vector2d, 6> hexagon;
    for (int v = 0; v < 6; ++v) {
      hexagon[v] = ProjectOntoFacePlane(neutral_in_face_[(*mouth_)[v]]);
    }
    mouth_orientation_ = TwiceSignedArea(hexagon) > 0 ? PolygonOrientation::kCounterClockwise
                                                      : PolygonOrientation::kClockwise;
  }
  in_feature_polygon_.assign(layout_.size(), 0);
  for (const std::optional<EyeMarkers>& eye : eyes_) {
    if (!eye) continue;
    for (const int m : {eye->inner_canthus, eye->outer_canthus, eye->upper_lid, eye->lower_lid}) {
      in_feature_polygon_[m] = 1;
    }
  }
  if (mouth_) {
    for (const int m : *mouth_) in_feature_polygon_[m] = 1;
  }
  last_displacement_in_face_.assign(layout_.size(), Eigen::Vector3d::Zero());
  anchor_displacement_in_face_.assign(layout_.size(), std::nullopt);
  neighbours_.resize(layout_.size());
  neighbour_displacement_when_seen_.resize(layout_.size());
  for (int m = 0; m < layout_.size(); ++m) {
    std::vector<std::pair<double, int>> by_distance;
    for (int n = 0; n < layout_.size(); ++n) {
      if (n != m) by_distance.push_back({(neutral_in_face_[n] - neutral_in_face_[m]).norm(), n});
    }
    std::sort(by_distance.begin(), by_distance.end());
    for (int k = 0; k < std::min<int>(kNeighbours, by_distance.size()); ++k) {
      neighbours_[m].push_back(by_distance[k].second);
    }
    neighbour_displacement_when_seen_[m].resize(neighbours_[m].size());
  }
}

TrackedFrame Tracker::Track(int frame, double time_s,
                            std::span<const Eigen::Vector3d> points_in_rig) {
  TrackedFrame result = Evaluate(frame, time_s, points_in_rig);
  Commit(result);
  return result;
}

Tracker::Prediction Tracker::Predict(int frame) const {
  // Eq. 2 over the longest run of consecutive labelled frames (at most three) that ends with the
  // last one: finite differences across a discarded frame would take a gap for one cycle.
  const int size = static_cast<int>(history_.size());
  int run = 1;
  while (run < std::min(size, 3) &&
         history_[size - run].frame - history_[size - run - 1].frame == 1) {
    ++run;
  }
  const int frames_since = frame - history_.back().frame;
  const double horizon_s = frames_since <= options_.max_extrapolated_frames
                               ? frames_since * options_.motion.cycle_time_s
                               : 0.0;
  std::vector<Rigid3> poses;
  for (int k = size - run; k < size; ++k) poses.push_back(history_[k].rig_from_face);
  Prediction prediction;
  prediction.rig_from_face = EstimatePoseMotion(poses, options_.motion).Predict(horizon_s);
  prediction.displacement_in_face.resize(layout_.size());
  std::vector<char> seen(layout_.size(), 0);
  std::vector<Eigen::Vector3d> displacements;
  for (int m = 0; m < layout_.size(); ++m) {
    displacements.clear();
    for (int k = size - 1; k >= size - run && history_[k].displacement_in_face[m]; --k) {
      displacements.insert(displacements.begin(), *history_[k].displacement_in_face[m]);
    }
    if (displacements.empty()) continue;
    seen[m] = 1;
    prediction.displacement_in_face[m] =
        EstimateVectorMotion<Eigen::Vector3d>(displacements, options_.motion).Predict(horizon_s);
  }
  // A marker not seen in the last labelled frame: where the face model fitted to the markers
  // seen put it, by Eq. 2 over the run's fitted faces. The muscles move a hidden marker with the
  // skin around it as the seen markers show, where the mean motion of its neighbours does not:
  // a mouth corner moves unlike the lips, the chin and the fold around it while the mouth talks,
  // and that mean put it 10 mm off, by its neighbour's point (stress take). Without fitted
  // faces: its last displacement, plus the mean motion of its neighbours since then.
  for (int m = 0; m < layout_.size(); ++m) {
    if (seen[m]) continue;
    displacements.clear();
    for (int k = size - 1; k >= size - run && !history_[k].fitted_displacement_in_face.empty() &&
                           history_[k].fitted_displacement_in_face[m];
         --k) {
      displacements.insert(displacements.begin(), *history_[k].fitted_displacement_in_face[m]);
    }
    if (!displacements.empty()) {
      prediction.displacement_in_face[m] =
          EstimateVectorMotion<Eigen::Vector3d>(displacements, options_.motion).Predict(horizon_s);
      continue;
    }
    Eigen::Vector3d neighbour_motion = Eigen::Vector3d::Zero();
    int count = 0;
    for (size_t k = 0; k < neighbours_[m].size(); ++k) {
      const int n = neighbours_[m][k];
      const std::optional<Eigen::Vector3d>& then = neighbour_displacement_when_seen_[m][k];
      if (!seen[n] || !then) continue;
      neighbour_motion += prediction.displacement_in_face[n] - *then;
      ++count;
    }
    prediction.displacement_in_face[m] =
        last_displacement_in_face_[m] +
        (count > 0 ? Eigen::Vector3d(neighbour_motion / count) : Eigen::Vector3d::Zero());
  }
  // Eq. 2's finite differences carry a marker's measurement noise into the prediction 3.2 times
  // over (x + v + a/2 from three positions): one position 1 mm off, as a lid marker merged with
  // the lit lid beside it gives, puts the prediction 3 mm off, nearer a spurious point than the
  // marker's own. So a marker is also looked for where it was (in the face frame, under the
  // predicted head pose): a point near either hypothesis may be its own. Moving markers are near
  // the first, still ones near the second.
  prediction.held_displacement_in_face = prediction.displacement_in_face;
  // A marker not seen in the last labelled frame is looked for where that frame's fitted face put
  // it as well: Eq. 2 over the fitted faces triples their noise too, and the faces fitted at a
  // fast turn's peak miss the markers by 2 mm RMS (stress seeds 1-5: 2 more returns within three
  // frames, 0-14 more labels within 1.5 mm a take, no more beyond it in all).
  for (int m = 0; m < layout_.size(); ++m) {
    if (seen[m]) {
      prediction.held_displacement_in_face[m] = *history_.back().displacement_in_face[m];
    } else if (!history_.back().fitted_displacement_in_face.empty() &&
               history_.back().fitted_displacement_in_face[m]) {
      prediction.held_displacement_in_face[m] = *history_.back().fitted_displacement_in_face[m];
    }
  }
  prediction.distractors_in_face = distractors_in_face_;
  return prediction;
}

TrackedFrame Tracker::EvaluateInitial(int frame, double time_s,
                                      std::span<const Eigen::Vector3d> points_in_rig) const {
  TrackedFrame result;
  result.frame = frame;
  result.time_s = time_s;
  result.point_count = static_cast<int>(points_in_rig.size());
  result.tracking_case = TrackingCase::kInitial;
  result.markers.resize(layout_.size());
  const InitialLabelling labelling = LabelInitialFrame(layout_, points_in_rig, options_.initial);
  if (!labelling.ok()) {
    result.message = "initial stage: " + labelling.message + "; trying the next frame";
    return result;
  }
  result.labelled = true;
  result.message = "initial stage: " + labelling.message;
  result.match_count = labelling.labelled;
  result.rig_from_face = labelling.rig_from_face;
  result.pose_rms_mm = labelling.rigid_rms_residual_mm;
  result.rigid_markers_used = labelling.rigid_labelled;
  const Rigid3 face_from_rig = result.rig_from_face.Inverse();
  for (int m = 0; m < layout_.size(); ++m) {
    const int point = labelling.point_of_marker[m];
    if (point < 0) continue;
    TrackedMarker& marker = result.markers[m];
    marker.state = TrackedMarkerState::kMeasured;
    marker.point = point;
    marker.position_in_rig = points_in_rig[point];
    marker.displacement_in_face = face_from_rig * marker.position_in_rig - neutral_in_face_[m];
  }
  for (int e = 0; e < 2; ++e) {
    if (!eyes_[e]) continue;
    const TrackedMarker& upper = result.markers[eyes_[e]->upper_lid];
    const TrackedMarker& lower = result.markers[eyes_[e]->lower_lid];
    if (upper.valid() && lower.valid()) {
      result.eyes[e] = ClassifyEye(layout_.NeutralLidDistance(*eyes_[e]), upper.position_in_rig,
                                   lower.position_in_rig, options_.eye_status);
    }
  }
  return result;
}

TrackedFrame Tracker::Evaluate(int frame, double time_s,
                               std::span<const Eigen::Vector3d> points_in_rig,
                               std::span<const SingleViewRay> single_view_rays) const {
  if (!initialised()) return EvaluateInitial(frame, time_s, points_in_rig);
  if (frame <= last_frame_) {
    throw BadInput(
        "tracker: frame " + std::to_string(frame),
        "frames must come in increasing order (the last was " + std::to_string(last_frame_) + ")");
  }
  const int markers = layout_.size();
  const int points = static_cast<int>(points_in_rig.size());
  TrackedFrame result;
  result.frame = frame;
  result.time_s = time_s;
  result.point_count = points;
  result.markers.resize(markers);
  result.match_threshold = std::max(
      options_.min_rigid_matches,
      static_cast<int>(std::ceil(options_.min_match_fraction * std::min(markers, points))));
  const Prediction prediction = Predict(frame);
  const auto rigid_matched_in = [&](const std::vector<int>& point_of_marker) {
    int matched = 0;
    for (const int m : rigid_) matched += point_of_marker[m] >= 0 ? 1 : 0;
    return matched;
  };

  // Horn's method on the markers `used` (matched, at in_face_of(m) in the face frame), dropping
  // the worst while it lies off the fit by more than rigid_outlier_mm and more than
  // min_rigid_matches remain; `used` ends as the markers kept.
  const auto fit_dropping_worst = [&](std::vector<int>& used, const auto& in_face_of,
                                      const std::vector<int>& point_of_marker) {
    HornAlignment fit;
    while (true) {
      std::vector<Eigen::Vector3d> in_face, in_rig;
      for (const int m : used) {
        in_face.push_back(in_face_of(m));
        in_rig.push_back(points_in_rig[point_of_marker[m]]);
      }
      fit = AlignHorn(in_face, in_rig);
      if (!fit.ok() || static_cast<int>(used.size()) <= options_.min_rigid_matches) break;
      size_t worst = used.size();
      double worst_error = options_.rigid_outlier_mm;
      for (size_t i = 0; i < used.size(); ++i) {
        const double error = (fit.q_from_p * in_face[i] - in_rig[i]).norm();
        if (error > worst_error) {
          worst_error = error;
          worst = i;
        }
      }
      if (worst == used.size()) break;
      used.erase(used.begin() + static_cast<std::ptrdiff_t>(worst));
    }
    return fit;
  };
  // The matched rigid markers at their neutral places: a rigid marker matched to a spurious
  // point must not tilt the head pose, and loses its match.
  const auto fit_rigid = [&](std::vector<int>& point_of_marker) {
    std::vector<int> used;
    for (const int m : rigid_) {
      if (point_of_marker[m] >= 0) used.push_back(m);
    }
    const std::vector<int> matched = used;
    const HornAlignment fit = fit_dropping_worst(
        used, [&](int m) { return neutral_in_face_[m]; }, point_of_marker);
    for (const int m : matched) {
      if (std::find(used.begin(), used.end(), m) == used.end()) point_of_marker[m] = -1;
    }
    return fit;
  };
  // Every matched marker at its place in the face frame in the last frame the rigid markers
  // posed (TrackerOptions::pose_from_all_matched); the matches themselves are kept.
  const auto fit_all_matched = [&](const std::vector<int>& point_of_marker) {
    std::vector<int> used;
    for (int m = 0; m < markers; ++m) {
      if (point_of_marker[m] >= 0 && anchor_displacement_in_face_[m]) used.push_back(m);
    }
    return fit_dropping_worst(
        used,
        [&](int m) {
          return Eigen::Vector3d(neutral_in_face_[m] + *anchor_displacement_in_face_[m]);
        },
        point_of_marker);
  };

  // The second hypothesis of every marker and the last frame's distractors, under a pose.
  std::vector<Eigen::Vector3d> held_in_rig, distractors_in_rig;
  const auto clutter_under = [&](const Rigid3& rig_from_face) {
    held_in_rig =
        PredictInRig(rig_from_face, neutral_in_face_, prediction.held_displacement_in_face);
    distractors_in_rig.clear();
    for (const Eigen::Vector3d& distractor : prediction.distractors_in_face) {
      distractors_in_rig.push_back(rig_from_face * distractor);
    }
    return ExpectedClutter{held_in_rig, distractors_in_rig, options_.distractor_radius_mm};
  };

  const auto match_under = [&](const Rigid3& rig_from_face) {
    CaseOutcome outcome;
    const std::vector<Eigen::Vector3d> predictions =
        PredictInRig(rig_from_face, neutral_in_face_, prediction.displacement_in_face);
    outcome.point_of_marker = AssignToPredictions(
        predictions, points_in_rig, options_.match_radius_mm, {}, {}, clutter_under(rig_from_face));
    outcome.match_count = static_cast<int>(std::count_if(outcome.point_of_marker.begin(),
                                                         outcome.point_of_marker.end(),
                                                         [](int p) { return p >= 0; }));
    std::ostringstream message;
    if (outcome.match_count < result.match_threshold) {
      message << "match count " << outcome.match_count << " below the threshold "
              << result.match_threshold;
      outcome.message = message.str();
      return outcome;
    }
    outcome.rigid_fit = fit_rigid(outcome.point_of_marker);
    const int rigid_matched = rigid_matched_in(outcome.point_of_marker);
    if (!outcome.rigid_fit.ok() || rigid_matched < options_.min_rigid_matches) {
      if (outcome.rigid_fit.ok()) {
        message << rigid_matched << " rigid markers matched, " << options_.min_rigid_matches
                << " needed";
      } else {
        message << "head pose from the matched rigid markers: " << outcome.rigid_fit.message;
      }
      if (!options_.pose_from_all_matched || outcome.match_count < options_.all_matched_min) {
        outcome.message = message.str();
        return outcome;
      }
      const HornAlignment all = fit_all_matched(outcome.point_of_marker);
      if (!all.ok() || all.rms_residual > options_.max_rigid_rms_mm) {
        message << "; from all " << outcome.match_count << " matched markers: "
                << (all.ok() ? std::to_string(all.rms_residual) + " mm RMS" : all.message);
        outcome.message = message.str();
        return outcome;
      }
      outcome.rigid_fit = all;
      outcome.pose_from_all_matched = true;
      outcome.ok = true;
      return outcome;
    }
    if (outcome.rigid_fit.rms_residual > options_.max_rigid_rms_mm) {
      message << "rigid markers fit the head pose to " << outcome.rigid_fit.rms_residual
              << " mm RMS, more than " << options_.max_rigid_rms_mm;
      outcome.message = message.str();
      return outcome;
    }
    outcome.ok = true;
    return outcome;
  };

  std::string log;
  TrackingCase served = TrackingCase::kKinematic;
  // Case 1: the kinematic prediction (Eq. 2).
  CaseOutcome outcome = match_under(prediction.rig_from_face);
  // Cases 2 and 3 register the markers, in the face frame, where they were in the last labelled
  // frame (those lost before it where they are predicted) to the points. They serve where Eq. 2
  // failed: a sudden turn, or frames after the blurred peak of a fast turn, whose displacements
  // Eq. 2's finite differences extrapolate with their noise tripled, while the expression has
  // changed little in those few frames. Stress takes 1-5, with Eq. 2's displacements instead:
  // 2, 4, 4, 5, 6 frames discarded against 0, 1, 1, 2, 1.
  std::vector<Eigen::Vector3d> held_in_face;
  if (!outcome.ok) {
    log = "case 1: " + outcome.message;
    for (int m = 0; m < markers; ++m) {
      held_in_face.push_back(neutral_in_face_[m] + prediction.held_displacement_in_face[m]);
    }
    // Case 2: the largest congruent triangle between the rigid markers and the points.
    served = TrackingCase::kCongruentTriangle;
    std::vector<Eigen::Vector3d> rigid_in_face;
    for (const int m : rigid_) rigid_in_face.push_back(held_in_face[m]);
    const auto match_under_triangle = [&](const CongruentTriangleMatch& triangle) {
      if (triangle.found()) return match_under(triangle.current_from_reference);
      CaseOutcome none;
      none.message = "no congruent triangle: " + triangle.message;
      return none;
    };
    outcome = match_under_triangle(
        FindLargestCongruentTriangle(rigid_in_face, points_in_rig, options_.triangle));
    // Case 3: the statistic method, refined by assignment ICP: on the whole clouds first (the
    // paper's, whatever the motion: a jump of 30 mm), then on the parts of them that Eq. 2's pose
    // overlaps (TrackerOptions::statistic_overlap_mm: most of the face unseen or false points).
    const auto statistic_case = [&] {
      CaseOutcome statistic_outcome;
      if (points < 4) {
        statistic_outcome.message = "fewer than 4 points";
        return statistic_outcome;
      }
      std::string messages;
      for (const bool overlapping : {false, true}) {
        const StatisticAlignment statistic =
            overlapping
                ? AlignStatisticOverlapping(held_in_face, points_in_rig, prediction.rig_from_face,
                                            options_.statistic_overlap_mm, options_.statistic)
                : AlignStatisticNear(held_in_face, points_in_rig, prediction.rig_from_face,
                                     options_.statistic);
        messages += overlapping ? "; on the overlap: " : "whole clouds: ";
        if (!statistic.ok()) {
          messages += "statistic method: " + statistic.message;
          continue;
        }
        const AssignmentIcpResult icp = RegisterByAssignment(
            held_in_face, points_in_rig, statistic.q_from_p, options_.statistic_icp);
        if (!icp.ok) {
          messages += "ICP from the statistic pose: " + icp.message;
          continue;
        }
        statistic_outcome = match_under(icp.rig_from_face);
        if (statistic_outcome.ok) return statistic_outcome;
        messages += statistic_outcome.message;
      }
      statistic_outcome.message = messages;
      return statistic_outcome;
    };
    // Last, Case 2 on NOTES.md 4.2's own reference set, the labelled markers, here every marker:
    // those labelled in the last labelled frame and those lost before it (where the fitted face or
    // their neighbours put them). A turned head or hair leaves too few rigid markers in view for a
    // triangle with support, or their few triangles congruent by chance with wrong points, and
    // the point cloud's moments (Case 3) follow what the cameras see of it; the whole face has
    // many more triangles, and a pose must then map as many of its markers onto points as the
    // match threshold asks, which no chance congruence does. After frames in which most of the
    // face was hidden or blurred (a fast turn's peak, a dark camera), the markers labelled last
    // are too few for that support, and the face is back. Stress takes 1-5, with the
    // displacements of Eq. 2: 3, 10, 4, 5, 6 frames discarded with the labelled markers alone, 2,
    // 4, 4, 5, 6 with every marker; no identity swaps either way. It runs after the paper's own
    // two fallbacks (the same frames discarded and the same labels when it ran before Case 3).
    const auto whole_face_case = [&] {
      CongruentTriangleOptions whole_face = options_.triangle;
      whole_face.min_support = std::max(whole_face.min_support, result.match_threshold);
      whole_face.max_reference_points = std::max(whole_face.max_reference_points, markers);
      return match_under_triangle(
          FindLargestCongruentTriangle(held_in_face, points_in_rig, whole_face));
    };
    if (!outcome.ok) {
      log += "; case 2: rigid markers: " + outcome.message;
      served = TrackingCase::kStatistic;
      outcome = statistic_case();
      if (!outcome.ok) {
        log += "; case 3: " + outcome.message;
        served = TrackingCase::kCongruentTriangle;
        outcome = whole_face_case();
        if (!outcome.ok) log += "; case 2: every marker: " + outcome.message;
      }
    }
  }
  result.match_count = outcome.match_count;
  if (!outcome.ok) {
    result.discarded = true;
    result.message = log + "; frame discarded";
    return result;
  }
  result.labelled = true;
  result.tracking_case = served;
  result.message = log;

  std::vector<int> point_of_marker = outcome.point_of_marker;
  HornAlignment fit = outcome.rigid_fit;
  std::vector<char> taken(points, 0);
  for (const int p : point_of_marker) {
    if (p >= 0) taken[p] = 1;
  }
  // Markers the case's pose left unmatched are matched again under the pose of the matched rigid
  // markers, which is better than the case's own (a fast turn, a coarse statistic pose).
  {
    std::vector<char> active(markers, 0);
    for (int m = 0; m < markers; ++m) active[m] = point_of_marker[m] < 0 ? 1 : 0;
    const std::vector<int> rematched = AssignToPredictions(
        PredictInRig(fit.q_from_p, neutral_in_face_, prediction.displacement_in_face),
        points_in_rig, options_.match_radius_mm, active, taken, clutter_under(fit.q_from_p));
    bool rigid_added = false;
    for (int m = 0; m < markers; ++m) {
      if (rematched[m] < 0) continue;
      point_of_marker[m] = rematched[m];
      taken[rematched[m]] = 1;
      rigid_added = rigid_added || layout_.markers[m].group == kRigidGroup;
    }
    if (rigid_added) {
      // Fewer than three rigid markers (a pose from all matched markers) give no fit of their
      // own; the pose stands.
      std::vector<int> refitted = point_of_marker;
      const HornAlignment rigid_fit = fit_rigid(refitted);
      if (rigid_fit.ok()) {
        fit = rigid_fit;
        point_of_marker = std::move(refitted);
      }
      for (int p = 0; p < points; ++p) taken[p] = 0;
      for (const int p : point_of_marker) {
        if (p >= 0) taken[p] = 1;
      }
    }
  }
  // The final pose (NOTES.md 4.2): Horn's method on every matched rigid marker, with Cauchy
  // weights so that one marker a millimetre or two off does not tilt the head. Where fewer than
  // min_rigid_matches rigid markers are matched even now, the case's pose came from all matched
  // markers, and so does this one, at their places in the frame the rigid markers last posed:
  // the few rigid markers alone, one of them off, would turn the head about the line through
  // the others (stress take 1, frame 272: three forehead markers, one 3.5 mm off, put the face
  // 10.8 mm RMS from the truth).
  {
    // The recovery below places no rigid marker: these are the frame's.
    result.rigid_markers_used = rigid_matched_in(point_of_marker);
    result.pose_from_all_matched =
        outcome.pose_from_all_matched && result.rigid_markers_used < options_.min_rigid_matches;
    std::vector<Eigen::Vector3d> in_face, in_rig;
    if (result.pose_from_all_matched) {
      for (int m = 0; m < markers; ++m) {
        if (point_of_marker[m] < 0 || !anchor_displacement_in_face_[m]) continue;
        in_face.push_back(neutral_in_face_[m] + *anchor_displacement_in_face_[m]);
        in_rig.push_back(points_in_rig[point_of_marker[m]]);
      }
    } else {
      for (const int m : rigid_) {
        if (point_of_marker[m] < 0) continue;
        in_face.push_back(neutral_in_face_[m]);
        in_rig.push_back(points_in_rig[point_of_marker[m]]);
      }
    }
    const RobustHornAlignment robust = AlignHornRobust(in_face, in_rig, options_.pose);
    if (robust.fit.ok()) fit = robust.fit;
  }
  if (result.pose_from_all_matched) {
    result.message += std::string(log.empty() ? "" : "; ") + "case " +
                      std::to_string(static_cast<int>(served)) + ": pose from all " +
                      std::to_string(outcome.match_count) +
                      " matched markers (too few rigid markers matched)";
  }
  const Rigid3& rig_from_face = fit.q_from_p;
  const Rigid3 face_from_rig = rig_from_face.Inverse();
  std::vector<TrackedMarkerState> states(markers, TrackedMarkerState::kMissing);
  for (int m = 0; m < markers; ++m) {
    if (point_of_marker[m] >= 0) states[m] = TrackedMarkerState::kMeasured;
  }

  // Knowledge-based recovery (NOTES.md 4.3) on face-frame positions.
  const auto expected_in_face = [&](int m) {
    return Eigen::Vector3d(neutral_in_face_[m] + prediction.displacement_in_face[m]);
  };
  // Unmatched points within the candidate radius of any of `lost` markers' predictions, nearest
  // first, at most max_candidates; but not a point nearer the prediction of another marker
  // without a point: that is the other marker's, which the group search below may give it (the
  // largest-perimeter hexagon otherwise takes the nasolabial fold's point, outside the mouth, as
  // the mouth's corner).
  const auto candidates_near = [&](const std::vector<int>& lost, double radius_mm) {
    std::vector<int> others;
    for (int m = 0; m < markers; ++m) {
      if (point_of_marker[m] < 0 && std::find(lost.begin(), lost.end(), m) == lost.end()) {
        others.push_back(m);
      }
    }
    std::vector<std::pair<double, int>> near;
    for (int p = 0; p < points; ++p) {
      if (taken[p]) continue;
      const Eigen::Vector3d in_face = face_from_rig * points_in_rig[p];
      double nearest = radius_mm;
      for (const int m : lost) nearest = std::min(nearest, (in_face - expected_in_face(m)).norm());
      if (nearest >= radius_mm) continue;
      const bool nearer_another = std::any_of(others.begin(), others.end(), [&](int m) {
        return (in_face - expected_in_face(m)).norm() < nearest;
      });
      if (!nearer_another) near.push_back({nearest, p});
    }
    std::sort(near.begin(), near.end());
    if (static_cast<int>(near.size()) > options_.recovery.max_candidates) {
      near.resize(options_.recovery.max_candidates);
    }
    std::vector<int> candidates;
    for (const auto& [distance, p] : near) candidates.push_back(p);
    return candidates;
  };
  const auto recover = [&](int m, int p) {
    point_of_marker[m] = p;
    taken[p] = 1;
    states[m] = TrackedMarkerState::kRecovered;
  };
  const auto in_plane = [&](int p) {
    return ProjectOntoFacePlane(face_from_rig * points_in_rig[p]);
  };
  for (int e = 0; e < 2; ++e) {
    if (!eyes_[e]) continue;
    const EyeMarkers& eye = *eyes_[e];
    // The canthi move little and are found first: a lost canthus takes the nearest unmatched
    // point within the canthus radius of its prediction.
    for (const int canthus : {eye.inner_canthus, eye.outer_canthus}) {
      if (point_of_marker[canthus] >= 0) continue;
      const std::vector<int> near = candidates_near({canthus}, options_.recovery.canthus_radius_mm);
      if (!near.empty()) {
        recover(canthus, near.front());
        result.eye_recovered[e] = true;
      }
    }
    // The quadrangle's corners: the canthi where matched, else where they are predicted to be. A
    // turned head hides the inner canthus in the hollow beside the nose (75-85 deg from every
    // camera on the standard take) while the lids show; a canthus moves little, so its
    // prediction serves as a corner (the canthus itself stays missing).
    if (point_of_marker[eye.inner_canthus] < 0 && point_of_marker[eye.outer_canthus] < 0) continue;
    const auto corner = [&](int canthus) {
      return point_of_marker[canthus] >= 0 ? in_plane(point_of_marker[canthus])
                                           : ProjectOntoFacePlane(expected_in_face(canthus));
    };
    const int upper = point_of_marker[eye.upper_lid];
    const int lower = point_of_marker[eye.lower_lid];
    // The upper lid lies above the lower in the face frame: a prediction that says otherwise
    // matched them crosswise, and both are decided again.
    const bool crossed = upper >= 0 && lower >= 0 && in_plane(upper).y() <= in_plane(lower).y();
    if (upper >= 0 && lower >= 0 && !crossed) continue;
    std::vector<int> candidate_points;
    for (const int p : {upper, lower}) {
      if (p >= 0) candidate_points.push_back(p);
    }
    for (const int p :
         candidates_near({eye.upper_lid, eye.lower_lid}, options_.recovery.candidate_radius_mm))
      candidate_points.push_back(p);
    std::vector<Eigen::Vector2d> candidates;
    for (const int p : candidate_points) candidates.push_back(in_plane(p));
    const std::optional<EyeLids> lids =
        FindEyeLids(corner(eye.inner_canthus), corner(eye.outer_canthus), candidates);
    if (!lids) {
      // No convex quadrangle: a crossed pair is not trusted, the lids are reported missing.
      if (crossed) {
        for (const int lid : {eye.upper_lid, eye.lower_lid}) {
          taken[point_of_marker[lid]] = 0;
          point_of_marker[lid] = -1;
          states[lid] = TrackedMarkerState::kMissing;
        }
      }
      continue;
    }
    for (const int p : {upper, lower}) {
      if (p >= 0) taken[p] = 0;
    }
    for (const auto& [lid, point] : {std::pair{eye.upper_lid, candidate_points[lids->upper]},
                                     std::pair{eye.lower_lid, candidate_points[lids->lower]}}) {
      if (point_of_marker[lid] == point) {
        taken[point] = 1;
      } else {
        recover(lid, point);
        result.eye_recovered[e] = true;
      }
    }
  }
  // A lid still lost that one camera alone sees: on that camera's ray through a detection no
  // point used (RecoveryOptions::single_view_lid_radius_mm), flagged as recovered. The image
  // fixes the lid's place across the ray; its depth comes from the face: where the ray meets the
  // plane facing out of the face through the lid's neutral position, since a lid moves up and
  // down its face. On the standard take that puts it 0.16 mm (median) from the truth; the depth
  // of Eq. 2's prediction, carried on from steep views, 1.7 mm.
  std::vector<std::optional<Eigen::Vector3d>> on_single_view_ray(markers);
  const double ray_radius_mm = options_.recovery.single_view_lid_radius_mm;
  const Eigen::Vector3d face_out_in_rig = rig_from_face.rotation * Eigen::Vector3d::UnitZ();
  for (int e = 0; e < 2 && ray_radius_mm > 0; ++e) {
    if (!eyes_[e]) continue;
    for (const int lid : {eyes_[e]->upper_lid, eyes_[e]->lower_lid}) {
      if (point_of_marker[lid] >= 0) continue;
      const Eigen::Vector3d predicted_in_rig = rig_from_face * expected_in_face(lid);
      const Eigen::Vector3d neutral_in_rig = rig_from_face * neutral_in_face_[lid];
      int near_rays = 0;
      Eigen::Vector3d near_on_ray;
      for (const SingleViewRay& ray : single_view_rays) {
        const double facing = ray.direction_in_rig.dot(face_out_in_rig);
        if (std::abs(facing) < kMinRayFacing) continue;
        const double along = (neutral_in_rig - ray.origin_in_rig).dot(face_out_in_rig) / facing;
        if (along <= 0) continue;
        const Eigen::Vector3d on_ray = ray.origin_in_rig + along * ray.direction_in_rig;
        if ((on_ray - predicted_in_rig).norm() >= ray_radius_mm) continue;
        ++near_rays;
        near_on_ray = on_ray;
      }
      if (near_rays != 1) continue;  // None, or ambiguous.
      on_single_view_ray[lid] = near_on_ray;
      states[lid] = TrackedMarkerState::kRecovered;
      result.eye_recovered[e] = true;
    }
  }
  if (mouth_) {
    const std::array<int, 6>& hexagon = *mouth_;
    std::vector<int> lost;
    std::array<std::optional<Eigen::Vector2d>, 6> found;
    for (int v = 0; v < 6; ++v) {
      if (point_of_marker[hexagon[v]] < 0) {
        lost.push_back(hexagon[v]);
      } else {
        found[v] = in_plane(point_of_marker[hexagon[v]]);
      }
    }
    const std::vector<int> candidate_points =
        lost.empty() ? std::vector<int>{}
                     : candidates_near(lost, options_.recovery.candidate_radius_mm);
    if (!candidate_points.empty()) {
      std::vector<Eigen::Vector2d> candidates;
      for (const int p : candidate_points) candidates.push_back(in_plane(p));
      MouthSearchOptions search = options_.recovery.mouth;
      search.orientation = mouth_orientation_;
      const std::optional<MouthHexagon> mouth = FindMouthHexagon(found, candidates, search);
      // An ambiguous hexagon (two labellings of the same perimeter) is not a recovery.
      if (mouth && !mouth->ambiguous) {
        for (int v = 0; v < 6; ++v) {
          if (mouth->candidate_for_vertex[v] >= 0) {
            recover(hexagon[v], candidate_points[mouth->candidate_for_vertex[v]]);
          }
        }
        result.mouth_recovered = true;
      }
    }
  }

  // Markers lost before the last labelled frame (rigid ones aside: the pose rests on them; lids
  // on a single view's ray aside: they have no point), among the points no other marker took:
  // where the match or the recovery gave one of them a lost neighbour's point, or none of them a
  // point, the group's common offset from its predictions gives them their own
  // (lost_marker_groups.h).
  {
    std::vector<int> lost;
    std::vector<char> claimed(points, 0);
    for (int m = 0; m < markers; ++m) {
      if (!history_.back().displacement_in_face[m] && layout_.markers[m].group != kRigidGroup &&
          !on_single_view_ray[m]) {
        lost.push_back(m);
      } else if (point_of_marker[m] >= 0) {
        claimed[point_of_marker[m]] = 1;
      }
    }
    std::vector<Eigen::Vector3d> predicted_in_face, free_in_face;
    std::vector<int> free_points, free_index(points, -1), current;
    for (int p = 0; p < points; ++p) {
      if (claimed[p]) continue;
      free_index[p] = static_cast<int>(free_points.size());
      free_points.push_back(p);
      free_in_face.push_back(face_from_rig * points_in_rig[p]);
    }
    for (const int m : lost) {
      predicted_in_face.push_back(expected_in_face(m));
      current.push_back(point_of_marker[m] >= 0 ? free_index[point_of_marker[m]] : -1);
    }
    const LostMarkerGroups groups =
        AssignLostMarkersByGroup(predicted_in_face, free_in_face, current, options_.lost_groups);
    // A marker the group moves is measured by the group's offset, or missing.
    for (size_t k = 0; k < lost.size(); ++k) {
      if (!groups.decided[k]) continue;
      const int m = lost[k];
      const int point =
          groups.point_of_marker[k] >= 0 ? free_points[groups.point_of_marker[k]] : -1;
      if (point == point_of_marker[m]) continue;
      point_of_marker[m] = point;
      states[m] = point >= 0 ? TrackedMarkerState::kMeasured : TrackedMarkerState::kMissing;
    }
    // Those still missing may come back alone, while the head turns slowly
    // (TrackerOptions::lone_point_max_turn_deg_per_s).
    if (history_.size() >= 2 && options_.lone_point_max_turn_deg_per_s > 0) {
      const GoodFrame& before = history_[history_.size() - 2];
      const double turn_deg =
          RotationAngleBetween(before.rig_from_face.RotationQuaternion(),
                               history_.back().rig_from_face.RotationQuaternion()) *
          180 / std::numbers::pi;
      const double interval_s =
          (history_.back().frame - before.frame) * options_.motion.cycle_time_s;
      if (turn_deg <= options_.lone_point_max_turn_deg_per_s * interval_s) {
        std::vector<int> missing;
        std::vector<Eigen::Vector3d> missing_predicted, points_in_face;
        std::vector<char> may_take, taken(points, 0);
        for (int m = 0; m < markers; ++m) {
          if (point_of_marker[m] >= 0) taken[point_of_marker[m]] = 1;
          if (point_of_marker[m] >= 0 || on_single_view_ray[m]) continue;
          missing.push_back(m);
          missing_predicted.push_back(expected_in_face(m));
          may_take.push_back(!history_.back().displacement_in_face[m] &&
                             layout_.markers[m].group != kRigidGroup && !in_feature_polygon_[m]);
        }
        for (int p = 0; p < points; ++p) points_in_face.push_back(face_from_rig * points_in_rig[p]);
        const std::vector<int> lone =
            AssignLonePoints(missing_predicted, may_take, points_in_face, std::move(taken),
                             prediction.distractors_in_face, options_.recovery.candidate_radius_mm,
                             options_.distractor_radius_mm);
        for (size_t k = 0; k < missing.size(); ++k) {
          if (lone[k] < 0) continue;
          point_of_marker[missing[k]] = lone[k];
          states[missing[k]] = TrackedMarkerState::kMeasured;
        }
      }
    }
  }

  // The mouth's and the eyes' markers keep their order (mouth_winding.h, feature_order.h): where
  // the points given to them break it, the doubtful ones are reported missing, and a recovery
  // all of whose markers were so reported did not serve.
  struct FeaturePoints {
    std::vector<Eigen::Vector2d> now, neutral;  // Face plane, of the markers with a point.
    std::vector<int> side_of, doubtful;
  };
  const auto add_point = [&](FeaturePoints& feature, int m, int side, bool doubtful) {
    if (point_of_marker[m] < 0) return;
    feature.now.push_back(in_plane(point_of_marker[m]));
    feature.neutral.push_back(ProjectOntoFacePlane(neutral_in_face_[m]));
    feature.side_of.push_back(side);
    // Not tracked through every frame of the history: just found again.
    doubtful =
        doubtful || !std::all_of(history_.begin(), history_.end(), [&](const GoodFrame& good) {
          return good.displacement_in_face[m].has_value();
        });
    if (doubtful) feature.doubtful.push_back(m);
  };
  const auto report_missing = [&](const FeaturePoints& feature, std::span<const int> markers_of,
                                  bool* recovered) {
    for (const int m : feature.doubtful) {
      point_of_marker[m] = -1;
      states[m] = TrackedMarkerState::kMissing;
    }
    *recovered = *recovered && std::any_of(markers_of.begin(), markers_of.end(), [&](int m) {
      return states[m] == TrackedMarkerState::kRecovered;
    });
  };
  if (mouth_) {
    FeaturePoints mouth;
    for (int v = 0; v < 6; ++v) {
      // The hexagon's A, B on one lip, C a corner, D, E on the other lip, F a corner.
      add_point(mouth, (*mouth_)[v], v < 2 ? 1 : (v == 3 || v == 4) ? -1 : 0, false);
    }
    if (!MouthKeepsItsWinding(mouth.now, mouth.neutral, mouth.side_of,
                              options_.recovery.mouth_winding)) {
      report_missing(mouth, *mouth_, &result.mouth_recovered);
    }
  }
  for (int e = 0; e < 2; ++e) {
    if (!eyes_[e]) continue;
    const EyeMarkers& eye = *eyes_[e];
    // The canthi above the lower lid, which is the one to doubt.
    FeaturePoints lids;
    add_point(lids, eye.inner_canthus, 1, false);
    add_point(lids, eye.outer_canthus, 1, false);
    add_point(lids, eye.lower_lid, -1, true);
    if (!KeepsOrderUpAndDown(lids.now, lids.neutral, lids.side_of,
                             options_.recovery.min_lid_gap_share)) {
      const int eye_markers[] = {eye.inner_canthus, eye.outer_canthus, eye.upper_lid,
                                 eye.lower_lid};
      report_missing(lids, eye_markers, &result.eye_recovered[e]);
    }
  }

  result.rig_from_face = rig_from_face;
  result.pose_rms_mm = fit.rms_residual;
  for (int m = 0; m < markers; ++m) {
    if (point_of_marker[m] < 0) continue;
    TrackedMarker& marker = result.markers[m];
    marker.state = states[m];
    marker.point = point_of_marker[m];
    marker.position_in_rig = points_in_rig[marker.point];
    marker.displacement_in_face = face_from_rig * marker.position_in_rig - neutral_in_face_[m];
  }
  for (int m = 0; m < markers; ++m) {
    if (!on_single_view_ray[m]) continue;
    TrackedMarker& marker = result.markers[m];
    marker.state = TrackedMarkerState::kRecovered;
    marker.position_in_rig = *on_single_view_ray[m];
    marker.displacement_in_face = face_from_rig * marker.position_in_rig - neutral_in_face_[m];
  }
  for (int e = 0; e < 2; ++e) {
    if (!eyes_[e]) continue;
    const TrackedMarker& upper = result.markers[eyes_[e]->upper_lid];
    const TrackedMarker& lower = result.markers[eyes_[e]->lower_lid];
    if (upper.valid() && lower.valid()) {
      result.eyes[e] = ClassifyEye(layout_.NeutralLidDistance(*eyes_[e]), upper.position_in_rig,
                                   lower.position_in_rig, options_.eye_status);
    }
  }
  std::vector<char> claimed(points, 0);
  for (const TrackedMarker& marker : result.markers) {
    if (marker.point >= 0) claimed[marker.point] = 1;
  }
  for (int p = 0; p < points; ++p) {
    if (!claimed[p]) result.distractors_in_face.push_back(face_from_rig * points_in_rig[p]);
  }
  return result;
}

void Tracker::Repose(const Rigid3& rig_from_face, TrackedFrame* frame) const {
  const Rigid3 face_from_rig = rig_from_face.Inverse();
  const Rigid3 new_from_old_face = face_from_rig * frame->rig_from_face;
  for (int m = 0; m < static_cast<int>(frame->markers.size()); ++m) {
    TrackedMarker& marker = frame->markers[m];
    if (!marker.valid()) continue;
    marker.displacement_in_face = face_from_rig * marker.position_in_rig - neutral_in_face_[m];
  }
  for (Eigen::Vector3d& distractor : frame->distractors_in_face) {
    distractor = new_from_old_face * distractor;
  }
  frame->rig_from_face = rig_from_face;
}

void Tracker::Commit(const TrackedFrame& result) {
  if (static_cast<int>(result.markers.size()) != layout_.size()) {
    throw BadInput("tracker: frame " + std::to_string(result.frame),
                   "the result has " + std::to_string(result.markers.size()) +
                       " markers, the template " + std::to_string(layout_.size()));
  }
  ++summary_.frames;
  last_frame_ = result.frame;
  if (!result.labelled) {
    if (initialised()) {
      ++summary_.discarded_frames;
    } else {
      ++summary_.unlabelled_frames;
    }
    last_case_.reset();
    return;
  }
  if (result.tracking_case == TrackingCase::kInitial) {
    initial_frame_ = result.frame;
    summary_.initial_frame = result.frame;
  } else {
    ++summary_.cases[static_cast<int>(result.tracking_case)];
  }
  summary_.recoveries["eye"] +=
      (result.eye_recovered[0] ? 1 : 0) + (result.eye_recovered[1] ? 1 : 0);
  summary_.recoveries["mouth"] += result.mouth_recovered ? 1 : 0;
  summary_.recoveries["fitted_face"] += result.acquired_at_fitted_face;
  distractors_in_face_ = result.distractors_in_face;
  GoodFrame good;
  good.frame = result.frame;
  good.rig_from_face = result.rig_from_face;
  good.displacement_in_face.resize(layout_.size());
  for (int m = 0; m < layout_.size(); ++m) {
    const TrackedMarker& marker = result.markers[m];
    switch (marker.state) {
      case TrackedMarkerState::kMissing:
        ++summary_.missing_samples;
        continue;
      case TrackedMarkerState::kRecovered:
        ++summary_.recovered_samples;
        break;
      default:
        ++summary_.measured_samples;
        break;
    }
    good.displacement_in_face[m] = marker.displacement_in_face;
    last_displacement_in_face_[m] = marker.displacement_in_face;
    if (!result.pose_from_all_matched)
      anchor_displacement_in_face_[m] = marker.displacement_in_face;
    for (size_t k = 0; k < neighbours_[m].size(); ++k) {
      const TrackedMarker& neighbour = result.markers[neighbours_[m][k]];
      neighbour_displacement_when_seen_[m][k] =
          neighbour.valid() ? std::optional<Eigen::Vector3d>(neighbour.displacement_in_face)
                            : std::nullopt;
    }
  }
  // Case 2 or 3 served after Case 1 because the motion broke from what Eq. 2 extrapolates (a
  // jump, the onset of a fast turn): the frames before the break would carry it into the next
  // predictions, so Eq. 2 starts again from this frame (constant position, then velocity).
  if ((result.tracking_case == TrackingCase::kCongruentTriangle ||
       result.tracking_case == TrackingCase::kStatistic) &&
      last_case_ == TrackingCase::kKinematic) {
    history_.clear();
  }
  history_.push_back(std::move(good));
  if (history_.size() > 3) history_.pop_front();
  last_case_ = result.tracking_case;
}

void Tracker::SetFittedDisplacements(
    int frame, std::vector<std::optional<Eigen::Vector3d>> displacement_in_face) {
  if (static_cast<int>(displacement_in_face.size()) != layout_.size()) {
    throw BadInput("tracker: fitted displacements of frame " + std::to_string(frame),
                   std::to_string(displacement_in_face.size()) + " markers, the template has " +
                       std::to_string(layout_.size()));
  }
  if (history_.empty() || history_.back().frame != frame || frame != last_frame_) return;
  history_.back().fitted_displacement_in_face = std::move(displacement_in_face);
}

TrackerPrediction Tracker::PredictNext() const {
  TrackerPrediction next;
  if (!initialised()) {
    next.reason = "no frame labelled yet";
    return next;
  }
  const Prediction prediction = Predict(last_frame_ + 1);
  next.positions_in_rig =
      PredictInRig(prediction.rig_from_face, neutral_in_face_, prediction.displacement_in_face);
  const double lost_radius_mm =
      std::max(options_.match_radius_mm, options_.recovery.candidate_radius_mm);
  next.search_radius_mm.assign(layout_.size(), options_.match_radius_mm);
  for (int m = 0; m < layout_.size(); ++m) {
    if (!history_.back().displacement_in_face[m]) next.search_radius_mm[m] = lost_radius_mm;
  }
  if (!last_case_) {
    next.reason = "the last frame was discarded";
    return next;
  }
  next.wants_full_frame = false;
  return next;
}

}  // namespace facecap
