#include "facecap/calib/rig_calibration.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "facecap/calib/pose_averaging.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

std::string Number(double value, const char* format = "%.2f") {
  char text[32];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

std::string CameraWhere(const CameraBoardViews& camera) { return "camera '" + camera.name + "'"; }

// "a.png, b.png, c.png and 7 more".
std::string ListNames(const std::vector<std::string>& names, size_t shown = 5) {
  std::string list;
  for (size_t i = 0; i < names.size() && i < shown; ++i) list += (i > 0 ? ", " : "") + names[i];
  if (names.size() > shown) list += " and " + std::to_string(names.size() - shown) + " more";
  return list;
}

double Median(std::vector<double> values) {
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  return values[middle];
}

// True when the corners span a plane region, not a line: a homography (Zhang) needs that.
bool SpansPlane(const std::vector<Eigen::Vector3d>& corners_in_board,
                const BoardObservation& seen) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int id : seen.corner_ids) mean += corners_in_board[id].head<2>();
  mean /= seen.size();
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (int id : seen.corner_ids) {
    const Eigen::Vector2d offset = corners_in_board[id].head<2>() - mean;
    scatter += offset * offset.transpose();
  }
  const Eigen::Vector2d eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter).eigenvalues();  // Ascending.
  return eigenvalues(0) > 0.01 * eigenvalues(1);
}

// One camera's state while calibrating.
struct CameraState {
  std::vector<int> used_views;                        // Ascending.
  std::vector<std::optional<Rigid3>> cam_from_board;  // Per time step, from Zhang / PnP.
  CameraCalibrationResult result;
};

// One run of Zhang's method (cv::calibrateCamera) over `used_views`: the camera's intrinsics and
// distortion, each view's cam_from_board (in the order of `used_views`) and the sum of squared
// corner errors.
struct ZhangFit {
  Camera camera;
  std::vector<Rigid3> cam_from_board;
  double squared_error_sum_px2 = 0;
  int corners = 0;
};

ZhangFit FitZhang(const std::vector<Eigen::Vector3d>& corners_in_board,
                  const CameraBoardViews& views, const std::vector<int>& used_views, int flags) {
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  ZhangFit fit;
  for (int t : used_views) {
    const BoardObservation& seen = *views.observations[t];
    object_points.emplace_back();
    image_points.emplace_back();
    for (int i = 0; i < seen.size(); ++i) {
      const Eigen::Vector3d& corner = corners_in_board[seen.corner_ids[i]];
      object_points.back().emplace_back(corner.x(), corner.y(), corner.z());
      image_points.back().emplace_back(seen.corners_px[i].x(), seen.corners_px[i].y());
    }
    fit.corners += seen.size();
  }
  cv::Mat camera_matrix, distortion;
  std::vector<cv::Mat> rotation_vectors, translation_vectors;
  // calibrateCamera returns the RMS over corners of the 2-D error's length.
  const double rms_px = cv::calibrateCamera(
      object_points, image_points, cv::Size(views.image_width, views.image_height), camera_matrix,
      distortion, rotation_vectors, translation_vectors, flags,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  fit.squared_error_sum_px2 = rms_px * rms_px * fit.corners;
  fit.camera.name = views.name;
  fit.camera.image_width = views.image_width;
  fit.camera.image_height = views.image_height;
  fit.camera.fx = camera_matrix.at<double>(0, 0);
  fit.camera.fy = camera_matrix.at<double>(1, 1);
  fit.camera.cx = camera_matrix.at<double>(0, 2);
  fit.camera.cy = camera_matrix.at<double>(1, 2);
  fit.camera.distortion = {distortion.at<double>(0), distortion.at<double>(1),
                           distortion.at<double>(2), distortion.at<double>(3),
                           distortion.at<double>(4)};
  for (size_t k = 0; k < used_views.size(); ++k) {
    Eigen::Vector3d rotation_vector, translation;
    cv::cv2eigen(rotation_vectors[k], rotation_vector);
    cv::cv2eigen(translation_vectors[k], translation);
    fit.cam_from_board.push_back(Rigid3::FromRotationVector(rotation_vector, translation));
  }
  return fit;
}

// The evidence for k3 (nested models): the drop in the sum of squared corner errors that freeing
// k3 buys, in units of the free fit's per-coordinate noise variance. Where the lens has no r^6
// term it follows a chi-square law with one degree of freedom; with a narrow lens (r <= 0.33 at
// f = 1200 px over 640x480) an unneeded k3 trades off against k2 and bends the model where no
// corner was seen (seen: 0.32 px at the image corners against 0.12 px with k3 held at 0).
double K3Evidence(const ZhangFit& free_k3, const ZhangFit& without_k3) {
  const int views = static_cast<int>(free_k3.cam_from_board.size());
  const int degrees_of_freedom = 2 * free_k3.corners - (9 + 6 * views);
  if (degrees_of_freedom <= 0 || free_k3.squared_error_sum_px2 <= 0) return 0;
  const double noise_variance_px2 = free_k3.squared_error_sum_px2 / degrees_of_freedom;
  return (without_k3.squared_error_sum_px2 - free_k3.squared_error_sum_px2) / noise_variance_px2;
}

// Zhang's method over `state->used_views`; rejects the worst view while its median error exceeds
// the limit, then keeps k3 only with the evidence the options ask for. Fills camera's intrinsics
// and distortion.
void CalibrateSingleCamera(const std::vector<Eigen::Vector3d>& corners_in_board,
                           const CameraBoardViews& views, const RigCalibrationOptions& options,
                           Camera* camera, CameraState* state) {
  while (true) {
    if (state->used_views.size() < 3) {
      std::vector<std::string> rejected;
      for (const RejectedView& view : state->result.views_rejected) rejected.push_back(view.name);
      if (state->used_views.empty()) {
        throw BadInput(CameraWhere(views),
                       "the board was never found in any of its " +
                           std::to_string(views.observations.size()) +
                           " images: " + ListNames(rejected),
                       "check --board (a checkerboard counts inner corners) and that the board "
                       "is in view, lit and in focus");
      }
      throw BadInput(CameraWhere(views),
                     "the board is usable in only " + std::to_string(state->used_views.size()) +
                         " images (at least 3 are needed); rejected: " + ListNames(rejected),
                     "capture more views of the board, tilted in different directions");
    }
    const ZhangFit free_k3 = FitZhang(corners_in_board, views, state->used_views, 0);

    double worst_error = -1;
    size_t worst = 0;
    for (size_t k = 0; k < state->used_views.size(); ++k) {
      const BoardObservation& seen = *views.observations[state->used_views[k]];
      std::vector<double> errors;
      for (int i = 0; i < seen.size(); ++i) {
        errors.push_back((ProjectBoardCorner(free_k3.camera, free_k3.cam_from_board[k],
                                             corners_in_board[seen.corner_ids[i]]) -
                          seen.corners_px[i])
                             .norm());
      }
      const double error = Median(errors);
      if (error > worst_error) {
        worst_error = error;
        worst = k;
      }
    }
    if (worst_error <= options.max_view_error_px) {
      const ZhangFit without_k3 =
          FitZhang(corners_in_board, views, state->used_views, cv::CALIB_FIX_K3);
      state->result.k3_evidence = K3Evidence(free_k3, without_k3);
      state->result.k3_estimated = state->result.k3_evidence >= options.min_k3_evidence;
      const ZhangFit& chosen = state->result.k3_estimated ? free_k3 : without_k3;
      state->result.single_camera_rms_px = std::sqrt(chosen.squared_error_sum_px2 / chosen.corners);
      *camera = chosen.camera;
      for (size_t k = 0; k < state->used_views.size(); ++k) {
        state->cam_from_board[state->used_views[k]] = chosen.cam_from_board[k];
      }
      return;
    }
    const int t = state->used_views[worst];
    state->result.views_rejected.push_back({t, views.view_names[t],
                                            "outlier: median reprojection error " +
                                                Number(worst_error) +
                                                " px after the single-camera calibration (limit " +
                                                Number(options.max_view_error_px) + " px)"});
    state->used_views.erase(state->used_views.begin() + static_cast<long>(worst));
  }
}

int SharedViews(const CameraState& a, const CameraState& b) {
  std::vector<int> shared;
  std::set_intersection(a.used_views.begin(), a.used_views.end(), b.used_views.begin(),
                        b.used_views.end(), std::back_inserter(shared));
  return static_cast<int>(shared.size());
}

// Maximum spanning tree of the view-sharing graph from camera 0 (Prim): each camera's initial
// pose comes through the neighbour it shares most views with. Returns (parent, child) edges in
// the order they were added, so a parent always precedes its children.
std::vector<std::pair<int, int>> SpanningTree(const std::vector<CameraBoardViews>& cameras,
                                              const std::vector<CameraState>& states,
                                              const RigCalibrationOptions& options) {
  const int count = static_cast<int>(states.size());
  std::vector<std::vector<int>> shared(count, std::vector<int>(count, 0));
  for (int i = 0; i < count; ++i) {
    for (int j = i + 1; j < count; ++j)
      shared[i][j] = shared[j][i] = SharedViews(states[i], states[j]);
  }
  for (int i = 0; i < count; ++i) {
    if (*std::max_element(shared[i].begin(), shared[i].end()) == 0) {
      throw BadInput(CameraWhere(cameras[i]),
                     "shares no view with any other camera: no time step where it and another "
                     "camera both saw the board",
                     "capture views where this camera and a neighbour see the board at once");
    }
  }
  std::vector<bool> in_tree(count, false);
  in_tree[0] = true;
  std::vector<std::pair<int, int>> edges;
  for (int added = 1; added < count; ++added) {
    int best_parent = -1, best_child = -1, best_shared = 0;
    for (int parent = 0; parent < count; ++parent) {
      if (!in_tree[parent]) continue;
      for (int child = 0; child < count; ++child) {
        if (!in_tree[child] && shared[parent][child] > best_shared) {
          best_parent = parent;
          best_child = child;
          best_shared = shared[parent][child];
        }
      }
    }
    if (best_child < 0) {
      std::vector<std::string> unlinked;
      for (int i = 0; i < count; ++i) {
        if (!in_tree[i]) unlinked.push_back("'" + cameras[i].name + "'");
      }
      throw BadInput("cameras " + ListNames(unlinked, unlinked.size()),
                     "share no view with camera '" + cameras[0].name +
                         "' or any camera linked to it, so their poses in the rig are unknown",
                     "capture views that link these cameras to the others");
    }
    if (best_shared < options.min_shared_views) {
      throw BadInput(
          "cameras '" + cameras[best_parent].name + "' and '" + cameras[best_child].name + "'",
          "share only " + std::to_string(best_shared) + " views (at least " +
              std::to_string(options.min_shared_views) +
              " are needed to place one relative to the other)",
          "capture more views where both see the board");
    }
    in_tree[best_child] = true;
    edges.emplace_back(best_parent, best_child);
  }
  return edges;
}

double MedianError(const Camera& camera, const Rigid3& rig_from_board,
                   const std::vector<Eigen::Vector3d>& corners_in_board,
                   const BoardObservation& seen) {
  std::vector<double> errors;
  for (int i = 0; i < seen.size(); ++i) {
    errors.push_back(
        (ProjectBoardCorner(camera, rig_from_board, corners_in_board[seen.corner_ids[i]]) -
         seen.corners_px[i])
            .norm());
  }
  return Median(errors);
}

}  // namespace

void RigCalibrationOptions::Check() const {
  if (min_corners < 4) throw BadInput("min corners", "must be >= 4");
  if (!(max_view_error_px > 0)) throw BadInput("max view error", "must be > 0 px");
  if (!(max_rig_error_px > 0)) throw BadInput("max rig error", "must be > 0 px");
  if (min_shared_views < 1) throw BadInput("min shared views", "must be >= 1");
  if (!(min_k3_evidence >= 0)) throw BadInput("min k3 evidence", "must be >= 0");
  bundle_adjustment.Check();
}

RigCalibration CalibrateRig(const BoardSpec& board, const std::vector<CameraBoardViews>& cameras,
                            const RigCalibrationOptions& options) {
  options.Check();
  if (cameras.size() < 2) {
    throw BadInput("calibration",
                   "a rig needs at least two cameras, got " + std::to_string(cameras.size()));
  }
  const size_t view_count = cameras[0].observations.size();
  for (const CameraBoardViews& camera : cameras) {
    if (camera.observations.size() != view_count || camera.view_names.size() != view_count) {
      throw BadInput(CameraWhere(camera),
                     "has " + std::to_string(camera.observations.size()) + " images but camera '" +
                         cameras[0].name + "' has " + std::to_string(view_count),
                     "every camera needs one image per capture, in the same order");
    }
  }
  const std::vector<Eigen::Vector3d> corners_in_board = BoardCornersInBoard(board);

  RigCalibration calibration;
  std::vector<CameraState> states(cameras.size());
  for (size_t c = 0; c < cameras.size(); ++c) {
    const CameraBoardViews& views = cameras[c];
    CameraState& state = states[c];
    state.result.name = views.name;
    state.cam_from_board.resize(view_count);
    for (size_t t = 0; t < view_count; ++t) {
      const std::optional<BoardObservation>& seen = views.observations[t];
      std::string reason;
      if (!seen || seen->size() == 0) {
        reason = "board not found";
      } else if (seen->size() < options.min_corners) {
        reason = "too few corners: " + std::to_string(seen->size()) + " (at least " +
                 std::to_string(options.min_corners) + " are needed)";
      } else if (!SpansPlane(corners_in_board, *seen)) {
        reason = "the corners found lie on one line";
      }
      if (reason.empty()) {
        state.used_views.push_back(static_cast<int>(t));
      } else {
        state.result.views_rejected.push_back({static_cast<int>(t), views.view_names[t], reason});
      }
    }
    Camera camera;
    CalibrateSingleCamera(corners_in_board, views, options, &camera, &state);
    calibration.rig.cameras.push_back(camera);
  }

  // Camera poses along the spanning tree: for each view two cameras share,
  // cam_child_from_cam_parent = cam_child_from_board * board_from_cam_parent.
  calibration.spanning_tree = SpanningTree(cameras, states, options);
  for (const auto& [parent, child] : calibration.spanning_tree) {
    std::vector<Rigid3> samples;
    for (int t : states[child].used_views) {
      if (states[parent].cam_from_board[t]) {
        samples.push_back(*states[child].cam_from_board[t] *
                          states[parent].cam_from_board[t]->Inverse());
      }
    }
    calibration.rig.cameras[child].cam_from_rig =
        RobustAveragePose(samples) * calibration.rig.cameras[parent].cam_from_rig;
  }

  // One board pose per time step: of the cameras' own estimates, the one the others agree with
  // best. Views that disagree with it are rejected.
  std::vector<Rigid3> rig_from_board(view_count);
  std::vector<bool> board_seen(view_count, false);
  for (size_t t = 0; t < view_count; ++t) {
    std::vector<int> seeing;
    for (size_t c = 0; c < cameras.size(); ++c) {
      if (states[c].cam_from_board[t]) seeing.push_back(static_cast<int>(c));
    }
    if (seeing.empty()) continue;
    double best_score = std::numeric_limits<double>::infinity();
    for (int candidate : seeing) {
      const Rigid3 pose = calibration.rig.cameras[candidate].cam_from_rig.Inverse() *
                          *states[candidate].cam_from_board[t];
      double score = 0;
      for (int c : seeing) {
        score += MedianError(calibration.rig.cameras[c], pose, corners_in_board,
                             *cameras[c].observations[t]);
      }
      if (score < best_score) {
        best_score = score;
        rig_from_board[t] = pose;
      }
    }
    for (int c : seeing) {
      const double error = MedianError(calibration.rig.cameras[c], rig_from_board[t],
                                       corners_in_board, *cameras[c].observations[t]);
      if (error > options.max_rig_error_px) {
        CameraState& state = states[c];
        state.result.views_rejected.push_back(
            {static_cast<int>(t), cameras[c].view_names[t],
             "inconsistent with the other cameras: median reprojection error " + Number(error) +
                 " px from the initial rig (limit " + Number(options.max_rig_error_px) +
                 " px); the board may be numbered from another corner"});
        state.cam_from_board[t].reset();
        std::erase(state.used_views, static_cast<int>(t));
      } else {
        board_seen[t] = true;
      }
    }
  }

  std::vector<BoardView> board_views;
  for (size_t c = 0; c < cameras.size(); ++c) {
    for (int t : states[c].used_views) {
      board_views.push_back({static_cast<int>(c), t, &*cameras[c].observations[t]});
    }
  }
  std::vector<bool> estimate_k3;
  for (const CameraState& state : states) estimate_k3.push_back(state.result.k3_estimated);
  calibration.bundle_adjustment =
      AdjustBoardBundle(corners_in_board, board_views, estimate_k3, options.bundle_adjustment,
                        &calibration.rig, &rig_from_board);

  // Reprojection errors after the adjustment, over the corners it kept.
  std::vector<double> squared_sums(cameras.size(), 0.0);
  double total_squared = 0;
  int total_corners = 0;
  for (size_t v = 0; v < board_views.size(); ++v) {
    const BoardView& view = board_views[v];
    CameraCalibrationResult& result = states[view.camera].result;
    const Camera& camera = calibration.rig.cameras[view.camera];
    ViewError view_error{view.view, cameras[view.camera].view_names[view.view]};
    double view_squared = 0;
    for (int i = 0; i < view.observation->size(); ++i) {
      if (!calibration.bundle_adjustment.inliers[v][i]) {
        ++result.outlier_corners;
        continue;
      }
      const double squared =
          (ProjectBoardCorner(camera, rig_from_board[view.view],
                              corners_in_board[view.observation->corner_ids[i]]) -
           view.observation->corners_px[i])
              .squaredNorm();
      squared_sums[view.camera] += squared;
      total_squared += squared;
      view_squared += squared;
      view_error.max_px = std::max(view_error.max_px, std::sqrt(squared));
      ++view_error.corners;
      ++result.corners_used;
      ++total_corners;
    }
    view_error.rms_px = std::sqrt(view_squared / std::max(view_error.corners, 1));
    result.view_errors.push_back(view_error);
  }
  for (size_t c = 0; c < cameras.size(); ++c) {
    CameraCalibrationResult& result = states[c].result;
    result.views_used = static_cast<int>(states[c].used_views.size());
    result.rms_px = std::sqrt(squared_sums[c] / std::max(result.corners_used, 1));
    std::sort(result.views_rejected.begin(), result.views_rejected.end(),
              [](const RejectedView& a, const RejectedView& b) { return a.view < b.view; });
    calibration.cameras.push_back(result);
  }
  calibration.rms_px = std::sqrt(total_squared / std::max(total_corners, 1));
  calibration.rig_from_board.resize(view_count);
  for (size_t t = 0; t < view_count; ++t) {
    if (board_seen[t]) calibration.rig_from_board[t] = rig_from_board[t];
  }
  return calibration;
}

}  // namespace facecap
