#include "facecap/calib/board_bundle_adjustment.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <array>
#include <memory>

#include "facecap/util/error.h"
#include "facecap/util/stopwatch.h"

namespace facecap {
namespace {

// Parameter blocks: intrinsics [fx fy cx cy], distortion [k1 k2 p1 p2 k3] (OpenCV's order),
// poses [rotation vector, translation].
using Pose6 = std::array<double, 6>;

Pose6 ToPose6(const Rigid3& pose) {
  const Eigen::Vector3d rotation = pose.RotationVector();
  return {rotation.x(),         rotation.y(),         rotation.z(),
          pose.translation.x(), pose.translation.y(), pose.translation.z()};
}

Rigid3 FromPose6(const Pose6& pose) {
  return Rigid3::FromRotationVector(Eigen::Vector3d(pose[0], pose[1], pose[2]),
                                    Eigen::Vector3d(pose[3], pose[4], pose[5]));
}

template <typename T>
void TransformPoint(const T* pose, const T* point, T* transformed) {
  ceres::AngleAxisRotatePoint(pose, point, transformed);
  for (int i = 0; i < 3; ++i) transformed[i] += pose[3 + i];
}

// Reprojection of one board corner. Auto-differentiated: the distortion below is a templated
// copy of Camera::Distort (OpenCV's model), which Jets need.
struct BoardCornerReprojection {
  BoardCornerReprojection(const Eigen::Vector3d& corner_in_board,
                          const Eigen::Vector2d& observed_px)
      : corner_in_board(corner_in_board), observed_px(observed_px) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* distortion, const T* cam_from_rig,
                  const T* rig_from_board, T* residuals) const {
    const T corner[3] = {T(corner_in_board.x()), T(corner_in_board.y()), T(corner_in_board.z())};
    T corner_in_rig[3], corner_in_cam[3];
    TransformPoint(rig_from_board, corner, corner_in_rig);
    TransformPoint(cam_from_rig, corner_in_rig, corner_in_cam);
    const T x = corner_in_cam[0] / corner_in_cam[2];
    const T y = corner_in_cam[1] / corner_in_cam[2];
    const T& k1 = distortion[0];
    const T& k2 = distortion[1];
    const T& p1 = distortion[2];
    const T& p2 = distortion[3];
    const T& k3 = distortion[4];
    const T r2 = x * x + y * y;
    const T radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const T x_distorted = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const T y_distorted = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    residuals[0] = intrinsics[0] * x_distorted + intrinsics[2] - observed_px.x();
    residuals[1] = intrinsics[1] * y_distorted + intrinsics[3] - observed_px.y();
    return true;
  }

  Eigen::Vector3d corner_in_board;
  Eigen::Vector2d observed_px;
};

struct CameraBlocks {
  std::array<double, 4> intrinsics;
  std::array<double, 5> distortion;
  Pose6 cam_from_rig;
};

// One least-squares pass over the corners marked in `use`.
ceres::Solver::Summary Solve(const std::vector<Eigen::Vector3d>& corners_in_board,
                             const std::vector<BoardView>& views,
                             const std::vector<std::vector<bool>>& use,
                             const std::vector<bool>& estimate_k3, double robust_loss_px,
                             int max_iterations, std::vector<CameraBlocks>* cameras,
                             std::vector<Pose6>* boards) {
  ceres::Problem problem;
  for (size_t v = 0; v < views.size(); ++v) {
    const BoardView& view = views[v];
    CameraBlocks& camera = (*cameras)[view.camera];
    for (int i = 0; i < view.observation->size(); ++i) {
      if (!use[v][i]) continue;
      auto* cost = new ceres::AutoDiffCostFunction<BoardCornerReprojection, 2, 4, 5, 6, 6>(
          new BoardCornerReprojection(corners_in_board[view.observation->corner_ids[i]],
                                      view.observation->corners_px[i]));
      ceres::LossFunction* loss =
          robust_loss_px > 0 ? new ceres::HuberLoss(robust_loss_px) : nullptr;
      problem.AddResidualBlock(cost, loss, camera.intrinsics.data(), camera.distortion.data(),
                               camera.cam_from_rig.data(), (*boards)[view.view].data());
    }
  }
  for (size_t c = 0; c < cameras->size(); ++c) {
    double* distortion = (*cameras)[c].distortion.data();
    if (!estimate_k3[c] && problem.HasParameterBlock(distortion)) {
      problem.SetManifold(distortion, new ceres::SubsetManifold(5, {4}));
    }
  }
  // Camera 0's frame is the rig frame.
  if (problem.HasParameterBlock((*cameras)[0].cam_from_rig.data())) {
    problem.SetParameterBlockConstant((*cameras)[0].cam_from_rig.data());
  }

  // Board poses are many and each touches only the cameras: eliminate them first (Schur).
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (Pose6& board : *boards) {
    if (problem.HasParameterBlock(board.data())) ordering->AddElementToGroup(board.data(), 0);
  }
  for (CameraBlocks& camera : *cameras) {
    for (double* block :
         {camera.intrinsics.data(), camera.distortion.data(), camera.cam_from_rig.data()}) {
      if (problem.HasParameterBlock(block)) ordering->AddElementToGroup(block, 1);
    }
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.linear_solver_ordering = ordering;
  solver_options.max_num_iterations = max_iterations;
  solver_options.function_tolerance = 1e-12;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  return summary;
}

}  // namespace

void BoardBundleAdjustmentOptions::Check() const {
  if (!(robust_loss_px > 0)) throw BadInput("robust loss", "must be > 0 px");
  if (!(outlier_px > robust_loss_px)) {
    throw BadInput("outlier threshold", "must be larger than the robust loss scale");
  }
  if (max_iterations < 1) throw BadInput("max iterations", "must be >= 1");
}

Eigen::Vector2d ProjectBoardCorner(const Camera& camera, const Rigid3& rig_from_board,
                                   const Eigen::Vector3d& corner_in_board) {
  return camera.ProjectFromCam(camera.cam_from_rig * (rig_from_board * corner_in_board));
}

BoardBundleAdjustmentSummary AdjustBoardBundle(const std::vector<Eigen::Vector3d>& corners_in_board,
                                               const std::vector<BoardView>& views,
                                               const std::vector<bool>& estimate_k3,
                                               const BoardBundleAdjustmentOptions& options,
                                               Rig* rig, std::vector<Rigid3>* rig_from_board) {
  options.Check();
  if (estimate_k3.size() != rig->cameras.size()) {
    throw Failure("board bundle adjustment", "needs one k3 flag per camera");
  }
  const Stopwatch stopwatch;
  std::vector<CameraBlocks> cameras;
  for (const Camera& camera : rig->cameras) {
    cameras.push_back({{camera.fx, camera.fy, camera.cx, camera.cy},
                       camera.distortion.ToArray(),
                       ToPose6(camera.cam_from_rig)});
  }
  std::vector<Pose6> boards;
  for (const Rigid3& pose : *rig_from_board) boards.push_back(ToPose6(pose));

  BoardBundleAdjustmentSummary summary;
  for (const BoardView& view : views) summary.inliers.emplace_back(view.observation->size(), true);
  const ceres::Solver::Summary robust =
      Solve(corners_in_board, views, summary.inliers, estimate_k3, options.robust_loss_px,
            options.max_iterations, &cameras, &boards);

  auto write_back = [&] {
    for (size_t c = 0; c < cameras.size(); ++c) {
      Camera& camera = rig->cameras[c];
      camera.fx = cameras[c].intrinsics[0];
      camera.fy = cameras[c].intrinsics[1];
      camera.cx = cameras[c].intrinsics[2];
      camera.cy = cameras[c].intrinsics[3];
      camera.distortion = Distortion::FromArray(cameras[c].distortion);
      if (c > 0) camera.cam_from_rig = FromPose6(cameras[c].cam_from_rig);
    }
    for (size_t b = 0; b < boards.size(); ++b) (*rig_from_board)[b] = FromPose6(boards[b]);
  };
  write_back();

  for (size_t v = 0; v < views.size(); ++v) {
    const BoardView& view = views[v];
    for (int i = 0; i < view.observation->size(); ++i) {
      const Eigen::Vector2d predicted =
          ProjectBoardCorner(rig->cameras[view.camera], (*rig_from_board)[view.view],
                             corners_in_board[view.observation->corner_ids[i]]);
      if ((predicted - view.observation->corners_px[i]).norm() > options.outlier_px) {
        summary.inliers[v][i] = false;
        ++summary.outlier_corners;
      }
    }
  }
  const ceres::Solver::Summary final_pass =
      Solve(corners_in_board, views, summary.inliers, estimate_k3, 0.0, options.max_iterations,
            &cameras, &boards);
  write_back();

  summary.iterations = static_cast<int>(robust.iterations.size() + final_pass.iterations.size());
  summary.converged = final_pass.termination_type == ceres::CONVERGENCE;
  summary.message = final_pass.message;
  summary.seconds = stopwatch.ElapsedSeconds();
  return summary;
}

}  // namespace facecap
