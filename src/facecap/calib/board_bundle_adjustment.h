#pragma once

// Joint refinement of a whole rig from board views (paper section 2.2; Zhang's method followed
// by bundle adjustment): every camera's fx fy cx cy, distortion k1 k2 p1 p2 k3 and cam_from_rig
// (camera 0 held fixed as the rig frame), and one rig_from_board per time step, minimising the
// reprojection error of every seen board corner with Ceres.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "facecap/calib/board_detection.h"
#include "facecap/camera/rig.h"
#include "facecap/geometry/rigid3.h"

namespace facecap {

// One camera seeing the board at one time step (`view` indexes rig_from_board).
struct BoardView {
  int camera = 0;
  int view = 0;
  const BoardObservation* observation = nullptr;
};

struct BoardBundleAdjustmentOptions {
  // Scale of the Huber loss of the first, robust pass (px): residuals beyond it count linearly,
  // so a few wrong corners cannot pull the solution.
  double robust_loss_px = 1.0;
  // After the robust pass, corners farther than this from their projection are outliers and the
  // second pass, plain least squares over the rest, gives the maximum-likelihood estimate under
  // Gaussian corner noise (and the RMS that OpenCV's calibrateCamera would report).
  double outlier_px = 3.0;
  int max_iterations = 100;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad option.
};

struct BoardBundleAdjustmentSummary {
  // Per BoardView, per corner: true when the corner was kept for the final pass.
  std::vector<std::vector<bool>> inliers;
  int outlier_corners = 0;
  int iterations = 0;  // Both passes.
  double seconds = 0;
  bool converged = false;
  std::string message;  // Ceres' message of the final pass.
};

// Refines `rig` and `rig_from_board` in place from `views`. Every camera and every
// rig_from_board entry that `views` refers to must start near the solution (Zhang + PnP).
// `estimate_k3` holds one flag per camera of `rig`: false keeps its k3 as it is.
BoardBundleAdjustmentSummary AdjustBoardBundle(const std::vector<Eigen::Vector3d>& corners_in_board,
                                               const std::vector<BoardView>& views,
                                               const std::vector<bool>& estimate_k3,
                                               const BoardBundleAdjustmentOptions& options,
                                               Rig* rig, std::vector<Rigid3>* rig_from_board);

// Distorted pixel of a board corner, the model the adjustment fits.
Eigen::Vector2d ProjectBoardCorner(const Camera& camera, const Rigid3& rig_from_board,
                                   const Eigen::Vector3d& corner_in_board);

}  // namespace facecap
