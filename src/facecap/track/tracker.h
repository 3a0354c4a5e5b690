#pragma once

// The knowledge-based tracker (paper section 4, NOTES.md 4.1-4.4 and 5.2; issue 8): follows every
// marker of the template through a take with a stable identity, separates the head's rigid
// motion (rig_from_face) from the expression (each marker's displacement in the face frame), and
// recovers lost eye and mouth markers.
//
// Per frame, after the initial stage has labelled a neutral frame (initial_labelling.h):
//  Case 1: predict the head pose and every marker's displacement by Eq. 2 (motion_model.h) and
//          match the points within match_radius_mm of the predictions, one to one (the match
//          count is the number matched). A marker is also looked for where it was in the last
//          labelled frame (Eq. 2 multiplies a position's noise by about 3), and the points no
//          marker took then are expected again as distractors in the same assignment;
//  Case 2: when the match count is below the threshold, the pose from the largest congruent
//          triangle between the template's rigid markers and the points, then match again;
//          Cases 2 and 3 take the markers where they were in the last labelled frame (Eq. 2 has
//          just failed);
//  Case 3: when that fails too, the pose from the statistic method on the whole clouds of the
//          markers and the points, then on the parts of them that Eq. 2's pose overlaps (each
//          refined by assignment ICP, point_registration.h), then match again; when that fails,
//          Case 2 between every marker (the paper's reference set, the labelled markers,
//          NOTES.md 4.2, with those lost before the last labelled frame) and the points, with a
//          support of the match threshold;
//  otherwise the frame is discarded and tracking goes on from the last good state.
// A case is accepted only when its match count reaches the threshold and Horn's method fits its
// matched rigid markers; markers it left unmatched are matched again under the pose Horn's
// method gives those rigid markers. Then missing eye and mouth markers are recovered from
// unmatched points (NOTES.md 4.3, geometry/feature_polygon_search.h), the head pose is
// re-estimated by Horn's method from all matched rigid markers, markers lost before the last
// labelled frame that the match or the recovery gave a lost neighbour's point, or no point at
// all, take their points again as a group (lost_marker_groups.h), one still missing takes a point
// alone near its prediction while the head turns slowly, and the displacements follow as
// position in the face frame minus the neutral position. The paper also drops a frame whose lost
// markers cannot all be recovered; here such markers are reported missing and the rest of the
// frame is kept, since an occluded marker would otherwise cost every frame it is hidden in.
//
// Eq. 2 runs over the consecutive labelled frames since the last break: a frame that Case 2 or 3
// served right after Case 1 broke the smooth motion the finite differences assume. A marker not
// seen in the last labelled frame is predicted where the face model fitted to the markers seen
// puts it, where the pipeline gives such fits (SetFittedDisplacements: the muscle solve of each
// frame, for the next); otherwise to move as its neighbours on the face have moved since it was
// last seen.
//
// Identities never swap: every match is a one-to-one gated assignment, and a marker that is not
// seen keeps its identity and is reported missing (never invented); it is matched again when a
// point reappears within the gate of its prediction. An eye's lids are decided together: when
// one is lost, or the prediction put the upper below the lower, the quadrangle search chooses
// both among the points near the eye.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "facecap/face/eye_status.h"
#include "facecap/geometry/congruent_triangles.h"
#include "facecap/geometry/convex_polygon.h"
#include "facecap/geometry/feature_polygon_search.h"
#include "facecap/geometry/rigid3.h"
#include "facecap/geometry/robust_horn_alignment.h"
#include "facecap/geometry/statistic_alignment.h"
#include "facecap/track/initial_labelling.h"
#include "facecap/track/lost_marker_groups.h"
#include "facecap/track/marker_template.h"
#include "facecap/track/motion_model.h"
#include "facecap/track/mouth_winding.h"
#include "facecap/track/point_registration.h"

namespace facecap {

// The knowledge-based recovery (NOTES.md 4.3) on the tracker's side: which points are
// candidates for the eye quadrangle and the mouth hexagon (geometry/feature_polygon_search.h).
struct RecoveryOptions {
  // A point is a candidate for a lost marker when its face-frame position lies within this
  // distance of the marker's predicted position (mm): wide enough for a blink or a mouth that
  // moves faster than Eq. 2 predicts, narrow enough to keep the neighbouring markers out.
  double candidate_radius_mm = 9.0;
  // A lost eye corner takes the nearest unmatched point only this near its prediction: the
  // canthi move little (a blink or a squint moves them 1-3 mm), and a spurious point a few
  // millimetres off (a lit fold of the lid) must not become the corner; one missing is better.
  double canthus_radius_mm = 5.0;
  // A lid that no point shows, seen by one camera only (a lower lid steeper than 70 deg to the
  // others when the eyes widen), is placed on that camera's ray through a detection no point
  // used, where the ray meets the plane facing out of the face through the lid's neutral
  // position, when that point lies within this distance of the lid's prediction and no other
  // such ray's does (mm). The image fixes the lid's height, which the eye's status depends on.
  double single_view_lid_radius_mm = 3.5;
  // At most this many candidates, nearest first, per eye or mouth.
  int max_candidates = 8;
  MouthSearchOptions mouth;  // Its orientation is set from the template's neutral hexagon.
  // The labelled mouth markers must wind as on the neutral face (mouth_winding.h).
  MouthWindingOptions mouth_winding;
  // Each canthus with a point lies above the lower lid's by at least this share of their neutral
  // gap (feature_order.h): else the lower lid, and the eye's markers just found again, are
  // reported missing. A lid point 6.7 mm off (a wrong two-view point) carried the lower lid's
  // prediction onto the outer canthus's point the next frame (stress seed 1, frames 92-93). Zero:
  // a closing eye may raise the lower lid to within a millimetre of the canthi, never above.
  double min_lid_gap_share = 0.0;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

// Which procedure served a frame (head_pose.csv's `case`): 0 the initial stage, 1-3 the paper's
// cases (NOTES.md 4.4).
enum class TrackingCase { kInitial = 0, kKinematic = 1, kCongruentTriangle = 2, kStatistic = 3 };

struct TrackerOptions {
  MotionModelOptions motion;  // cycle_time_s: 1 / frame rate.
  InitialLabellingOptions initial;
  // Case 2: support 4 rejects chance congruences with non-rigid points, at the price of needing
  // four rigid markers in view.
  CongruentTriangleOptions triangle = [] {
    CongruentTriangleOptions options;
    options.min_support = 4;
    return options;
  }();
  StatisticAlignmentOptions statistic;
  // Where the whole clouds give Case 3 no pose, it takes the moments of the markers that Eq. 2's
  // pose puts within this distance of a point and of the points within it of a marker
  // (AlignStatisticOverlapping): at a fast turn's
  // blurred peak the cameras reconstruct some 20 of the 48 markers, and the stress takes' false
  // points lie up to 400 mm from the face, so that the moments of every marker against every
  // point missed the head's rotation by 50 deg (stress seed 1, frame 157), while Eq. 2's pose,
  // some 7 deg off there, tells which parts of the two clouds can be the same markers.
  double statistic_overlap_mm = 15.0;
  AssignmentIcpOptions statistic_icp;
  RecoveryOptions recovery;
  // Markers lost before the last labelled frame, re-acquired as groups (lost_marker_groups.h).
  LostMarkerGroupOptions lost_groups;
  EyeStatusOptions eye_status;

  // The neighbourhood of a prediction in which a point is taken as its marker (mm).
  double match_radius_mm = 4.0;
  // A point within this distance of where a point no marker took lay in the last labelled frame
  // (face frame, under the frame's pose) may be taken as that distractor again, in the same
  // one-to-one assignment as the markers: a marker then takes a spurious point only when its
  // own is not nearer its prediction by the difference of the two gates.
  double distractor_radius_mm = 2.0;
  // The match-count threshold, as a share of the template's markers or of the frame's points,
  // whichever is fewer: a turned head shows only part of the face to two cameras (the standard
  // take reconstructs 27 of 48 markers at 35 deg of yaw), and what it shows must still match.
  double min_match_fraction = 0.5;
  // Eq. 2 extrapolates the motion over at most this many frames since the last labelled one;
  // after a longer run of discarded frames the prediction is the last good state itself
  // (issue 8: tracking goes on from the last good state), not that motion carried on for a
  // second, which would leave the rigid template nowhere near the face for Cases 2 and 3.
  int max_extrapolated_frames = 3;
  // A case is accepted only with this many matched rigid markers whose Horn fit has at most
  // max_rigid_rms_mm RMS residual; a rigid match off by more than rigid_outlier_mm from the
  // fit is dropped as a wrong match. Four, not Horn's three: three points leave the fit a
  // residual of three degrees of freedom, so that most of one point's error passes into the
  // pose instead of showing (a point a few millimetres off turns the head about the line
  // through the other two), and the forehead's markers, often the only rigid ones a turned
  // head shows, lie near a line. Stress takes 1-5: head pose RMS 0.39-0.59 deg / 0.59-0.95 mm
  // with three, 0.34-0.48 deg / 0.49-0.73 mm with four (the frames with fewer posed from all
  // matched markers, below).
  int min_rigid_matches = 4;
  double max_rigid_rms_mm = 1.5;
  double rigid_outlier_mm = 2.5;
  // Where fewer rigid markers than that are matched (a camera dark, the head turned from the
  // others) but the match count is met by at least all_matched_min markers, the pose is Horn's
  // method on every matched marker at its place in the face frame in the last frame the rigid
  // markers posed, held to the same max_rigid_rms_mm, instead of the frame being discarded. The
  // expression's change since that frame is then part of the pose's error; the image refinement
  // (head_pose_refinement.h) corrects it from the rigid markers' single views where it can.
  bool pose_from_all_matched = true;
  int all_matched_min = 8;
  // The final head pose's robust fit to the matched rigid markers.
  RobustHornOptions pose;
  // A marker lost before the last labelled frame that neither the match nor its group found
  // (not an eye's or the mouth's: the recovery places those by their polygon's shape) takes the
  // only free point within the recovery's candidate_radius_mm of its prediction, where that point
  // has just appeared (no point lay free there in the last frame: not a lost neighbour's nor a
  // lasting spurious one) and no other missing marker is predicted that near it, while the head
  // turns slower than this between the last two labelled frames (deg/s). A prediction that
  // drifted while the marker was hidden can miss its point by 4-8 mm when it comes back (a brow
  // seen by one camera for a while on the standard take, whose muscles no seen marker shows), and
  // in a fast turn the points are the pieces of streaks, 5 mm off: without the limit, a few more
  // returns within three frames on stress seeds 1-5, but such points taken. With it, measured
  // when it came in (before pipeline/hidden_marker_placement.h): 57 of 58 returns on the standard
  // take (56), 513 of 615 on the stress seeds (512), 13 more labels within 1.5 mm, none beyond
  // it. 0: off.
  double lone_point_max_turn_deg_per_s = 90;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

enum class TrackedMarkerState {
  kMissing,    // Not seen in this frame: no position.
  kMeasured,   // Matched to a reconstructed point.
  kRecovered,  // Found by the knowledge-based recovery (NOTES.md 4.3).
  kFilled,     // Interpolated across a short gap (gap_filling.h), flagged as such.
};

std::string_view TrackedMarkerStateName(TrackedMarkerState state);

struct TrackedMarker {
  TrackedMarkerState state = TrackedMarkerState::kMissing;
  Eigen::Vector3d position_in_rig = Eigen::Vector3d::Zero();
  // Position in the face frame minus the neutral position (mm).
  Eigen::Vector3d displacement_in_face = Eigen::Vector3d::Zero();
  // Index into the frame's points; -1 unless measured or recovered (and -1 for a lid recovered
  // on a single view's ray).
  int point = -1;

  bool valid() const { return state != TrackedMarkerState::kMissing; }
};

struct TrackedFrame {
  int frame = 0;
  double time_s = 0.0;
  // False before the initial stage succeeded and for discarded frames.
  bool labelled = false;
  bool discarded = false;  // Tracking had started and no case served.
  TrackingCase tracking_case = TrackingCase::kInitial;
  std::string message;  // Why a frame is not labelled; which cases failed and why.
  int point_count = 0;
  // Match count of the case that served (of the last one tried when discarded).
  int match_count = 0;
  int match_threshold = 0;
  Rigid3 rig_from_face;        // Horn's method on the labelled rigid markers.
  double pose_rms_mm = 0.0;    // Its RMS residual.
  int rigid_markers_used = 0;  // In that fit.
  // Too few rigid markers: the pose is Horn's method on every matched marker
  // (TrackerOptions::pose_from_all_matched).
  bool pose_from_all_matched = false;
  std::vector<TrackedMarker> markers;  // In template order.
  // Per eye (index 0 the subject's left, 1 the right): nullopt unless both lids are labelled.
  std::array<std::optional<EyeStatus>, 2> eyes;
  // Recovery events: an eye (0 left, 1 right) or the mouth that had markers recovered.
  std::array<bool, 2> eye_recovered = {false, false};
  bool mouth_recovered = false;
  // Missing markers the pipeline found where the muscle solve's fitted face puts them
  // (pipeline/fitted_face_acquisition.h), recovered markers too.
  int acquired_at_fitted_face = 0;
  // The points no marker took, in the face frame: spurious points (a lit eyelid or lip seen by
  // two cameras, a wrong correspondence) that the next frame's matching expects again.
  std::vector<Eigen::Vector3d> distractors_in_face;

  int CountState(TrackedMarkerState state) const;
};

struct TrackingSummary {
  int frames = 0;
  int initial_frame = -1;     // The frame the initial stage labelled; -1 while none.
  int unlabelled_frames = 0;  // Frames before it.
  int discarded_frames = 0;
  std::map<int, int> cases = {{1, 0}, {2, 0}, {3, 0}};  // Frames served, keyed by case.
  // Recovery events (frames x eyes with markers recovered, frames with mouth markers recovered,
  // markers found at the fitted face).
  std::map<std::string, int> recoveries = {{"eye", 0}, {"mouth", 0}, {"fitted_face", 0}};
  int64_t measured_samples = 0;
  int64_t recovered_samples = 0;
  int64_t missing_samples = 0;  // Marker-frames of labelled frames with no position.
};

// The speed hook (issue 8 item 9): where the next frame's markers are expected, so that the
// detector examines windows around their projections only (NOTES.md 7).
// The viewing ray, in the rig frame, of a detection that no reconstructed point used: what a
// marker seen by one camera only leaves of itself.
struct SingleViewRay {
  Eigen::Vector3d origin_in_rig = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_in_rig = Eigen::Vector3d::UnitZ();  // Unit length.
};

struct TrackerPrediction {
  // True when the detector should examine the whole frame: before the initial stage and after a
  // discarded frame. Within a frame, when Case 1 does not serve the window-mode detections, the
  // pipeline evaluates the full frame's detections instead (Tracker::Evaluate, then Commit).
  bool wants_full_frame = true;
  std::string reason;  // Why the whole frame, when it is wanted.
  // Predicted position of every marker (template order) in the rig frame; empty before the
  // initial stage.
  std::vector<Eigen::Vector3d> positions_in_rig;
  // Per marker, the radius of the sphere around its prediction that a search window must hold
  // (mm): the match radius, and for a marker not seen in the last labelled frame the recovery's
  // candidate radius, the farthest from its prediction that any stage takes a point for it (a
  // mouth marker lost while the jaw opens is found again there, not only within the gate).
  std::vector<double> search_radius_mm;
};

class Tracker {
 public:
  // Throws facecap::Error (kBadInput) for an invalid template or options.
  explicit Tracker(MarkerTemplate layout, const TrackerOptions& options = {});

  // Evaluate then Commit.
  TrackedFrame Track(int frame, double time_s, std::span<const Eigen::Vector3d> points_in_rig);

  // The result of one frame without changing the tracker's state, so that the pipeline can
  // evaluate window-mode detections, and when Case 1 did not serve, evaluate the full frame's
  // detections instead before committing one of them.
  // `single_view_rays`: the detections no point used, for the lids' recovery
  // (RecoveryOptions::single_view_lid_radius_mm).
  TrackedFrame Evaluate(int frame, double time_s, std::span<const Eigen::Vector3d> points_in_rig,
                        std::span<const SingleViewRay> single_view_rays = {}) const;
  // Makes `result` (from Evaluate on this tracker's current state) the latest frame.
  void Commit(const TrackedFrame& result);

  TrackerPrediction PredictNext() const;

  // The face model's displacement of every marker (template order, face frame), fitted to the
  // markers of `frame`, the last committed one (the expression solve of paper section 5);
  // nullopt where the fit does not place a marker. From then on a marker that frame did not see
  // is predicted where the fitted faces put it (Eq. 2 over them) instead of from its
  // neighbours' motion. Ignored unless `frame` is the last
  // labelled frame. Throws facecap::Error (kBadInput) for a wrong marker count.
  void SetFittedDisplacements(int frame,
                              std::vector<std::optional<Eigen::Vector3d>> displacement_in_face);

  // A labelled frame from Evaluate re-expressed under a better head pose (the pose refined in
  // the images): the pose, every marker's displacement and the distractors follow it.
  void Repose(const Rigid3& rig_from_face, TrackedFrame* frame) const;
  // The template's neutral positions in the face frame, and its rigid markers.
  std::span<const Eigen::Vector3d> neutral_in_face() const { return neutral_in_face_; }
  std::span<const int> rigid_markers() const { return rigid_; }

  bool initialised() const { return initial_frame_ >= 0; }
  const MarkerTemplate& layout() const { return layout_; }
  const TrackerOptions& options() const { return options_; }
  const TrackingSummary& summary() const { return summary_; }

 private:
  struct GoodFrame {
    int frame = 0;
    Rigid3 rig_from_face;
    std::vector<std::optional<Eigen::Vector3d>> displacement_in_face;
    // The fitted face's, of every marker (SetFittedDisplacements); empty when not given.
    std::vector<std::optional<Eigen::Vector3d>> fitted_displacement_in_face;
  };
  struct Prediction {
    Rigid3 rig_from_face;
    std::vector<Eigen::Vector3d> displacement_in_face;  // Eq. 2.
    // Each marker's displacement in the last labelled frame (the fitted face's, for a marker not
    // seen there, where given): the second hypothesis of the match (see Predict).
    std::vector<Eigen::Vector3d> held_displacement_in_face;
    std::vector<Eigen::Vector3d> distractors_in_face;  // Of the last labelled frame.
  };

  Prediction Predict(int frame) const;
  TrackedFrame EvaluateInitial(int frame, double time_s,
                               std::span<const Eigen::Vector3d> points_in_rig) const;

  MarkerTemplate layout_;
  TrackerOptions options_;
  std::vector<Eigen::Vector3d> neutral_in_face_;
  std::vector<int> rigid_;
  std::optional<EyeMarkers> eyes_[2];
  std::optional<std::array<int, 6>> mouth_;
  PolygonOrientation mouth_orientation_ = PolygonOrientation::kAny;
  // Per marker: a corner of an eye's quadrangle or of the mouth's hexagon (NOTES.md 4.3).
  std::vector<char> in_feature_polygon_;
  // Per marker, its nearest markers on the neutral face, and their displacements in the frame
  // it was last seen: without fitted faces, a lost marker is predicted to move as its
  // neighbours have moved since.
  std::vector<std::vector<int>> neighbours_;
  std::vector<std::vector<std::optional<Eigen::Vector3d>>> neighbour_displacement_when_seen_;

  int initial_frame_ = -1;
  int last_frame_ = -1;
  std::optional<TrackingCase> last_case_;             // nullopt: the last frame was not labelled.
  std::vector<Eigen::Vector3d> distractors_in_face_;  // Of the last labelled frame.
  std::deque<GoodFrame> history_;  // The last three labelled frames, oldest first.
  // Per marker: its displacement when last seen, the prediction for a marker lost for longer
  // than the history holds.
  std::vector<Eigen::Vector3d> last_displacement_in_face_;
  // Per marker: its displacement in the last frame whose pose the rigid markers gave, where a
  // pose from all matched markers places it. Not the displacements of frames posed that way:
  // their pose's error would pass into them and from them into the next pose, and the pose
  // would drift.
  std::vector<std::optional<Eigen::Vector3d>> anchor_displacement_in_face_;
  TrackingSummary summary_;
};

}  // namespace facecap
