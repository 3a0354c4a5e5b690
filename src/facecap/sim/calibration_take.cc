#include "facecap/sim/calibration_take.h"

#include <cmath>
#include <numbers>
#include <opencv2/core/persistence.hpp>

#include "facecap/camera/rig_io.h"
#include "facecap/geometry/rotation.h"
#include "facecap/io/csv.h"
#include "facecap/io/frame_sink.h"
#include "facecap/sim/pixel_rays.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"
#include "facecap/util/progress.h"

namespace facecap {
namespace fs = std::filesystem;

void CalibrationTakeOptions::Check() const {
  BoardSpec::Parse(board);
  if (views < 1 || views > 1000) throw BadInput("--views", "must be in [1, 1000]");
  if (!(max_tilt_deg >= 0 && max_tilt_deg < 70))
    throw BadInput("max_tilt_deg", "must be in [0, 70)");
  if (!(target_in_rig.z() > 0))
    throw BadInput("target_in_rig", "must lie in front of the rig (z > 0)");
  sensor.Check();
  lighting.Check();
}

namespace {

Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// Whether every corner and the sheet outline project well inside every image with the board's
// front towards the camera.
bool SeenWholeByEveryCamera(const Rig& rig, const Board& board, const Rigid3& rig_from_board,
                            double margin_px) {
  const Eigen::Vector4d sheet = board.SheetBounds();
  std::vector<Eigen::Vector3d> points = board.corners_in_board();
  for (double x : {sheet[0], sheet[2]}) {
    for (double y : {sheet[1], sheet[3]}) points.emplace_back(x, y, 0);
  }
  const Eigen::Vector3d normal_in_rig = rig_from_board.rotation.col(2);
  const double front = board.front_is_negative_z() ? -1 : 1;
  for (const Camera& camera : rig.cameras) {
    const Eigen::Vector3d to_camera =
        (camera.CenterInRig() - rig_from_board.translation).normalized();
    // At least 25 degrees from grazing so that every corner is well defined.
    if (front * normal_in_rig.dot(to_camera) < std::sin(25.0 * std::numbers::pi / 180))
      return false;
    for (size_t i = 0; i < points.size(); ++i) {
      const std::optional<Eigen::Vector2d> pixel = camera.Project(rig_from_board * points[i]);
      // The sheet's outer corners may lie outside the image; the pattern must not.
      const double margin = i < board.corners_in_board().size() ? margin_px : -1e9;
      if (!pixel || pixel->x() < margin || pixel->y() < margin ||
          pixel->x() > camera.image_width - 1 - margin ||
          pixel->y() > camera.image_height - 1 - margin) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

std::vector<Rigid3> MakeBoardPoses(const Rig& rig, const Board& board,
                                   const CalibrationTakeOptions& options, SimRandom& random) {
  // The pattern's centre in the board frame.
  Eigen::Vector3d pattern_centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& corner : board.corners_in_board()) pattern_centre += corner;
  pattern_centre /= static_cast<double>(board.corners_in_board().size());
  // Facing the rig: board axes along the rig's, flipped about x when the pattern reads right
  // from +z (so that its front is towards the cameras).
  const Eigen::Matrix3d facing = board.front_is_negative_z()
                                     ? Eigen::Matrix3d::Identity()
                                     : AxisRotation(Eigen::Vector3d::UnitX(), std::numbers::pi);
  const double tilt = options.max_tilt_deg * std::numbers::pi / 180;
  std::vector<Rigid3> poses;
  for (int view = 0; view < options.views; ++view) {
    bool found = false;
    for (int attempt = 0; attempt < 2000 && !found; ++attempt) {
      // Tilts alternate in sign between views so that the set spans both directions about both
      // axes (what Zhang's method needs to pin down the focal length).
      const double sign_x = (view % 2 == 0) ? 1 : -1;
      const double sign_y = (view % 4 < 2) ? 1 : -1;
      const double tilt_x = sign_x * random.Uniform(0.25, 1.0) * tilt;
      const double tilt_y = sign_y * random.Uniform(0.25, 1.0) * tilt;
      const double roll = random.Uniform(-20, 20) * std::numbers::pi / 180;
      const double scale = random.Uniform(0.8, 1.15);
      const Eigen::Vector3d shift(random.Uniform(-40, 40), random.Uniform(-30, 30), 0);
      Rigid3 rig_from_board;
      rig_from_board.rotation = AxisRotation(Eigen::Vector3d::UnitX(), tilt_x) *
                                AxisRotation(Eigen::Vector3d::UnitY(), tilt_y) *
                                AxisRotation(Eigen::Vector3d::UnitZ(), roll) * facing;
      const Eigen::Vector3d centre_in_rig = options.target_in_rig * scale + shift;
      rig_from_board.translation = centre_in_rig - rig_from_board.rotation * pattern_centre;
      if (SeenWholeByEveryCamera(rig, board, rig_from_board, options.image_margin_px)) {
        poses.push_back(rig_from_board);
        found = true;
      }
    }
    if (!found) {
      throw BadInput("--board '" + board.spec().text + "'",
                     "no pose found in which every camera of the rig sees the whole board",
                     "use a smaller board (fewer or smaller squares) or a rig whose cameras "
                     "overlap more");
    }
  }
  return poses;
}

void WriteCalibrationTake(const Rig& rig, const CalibrationTakeOptions& options,
                          const fs::path& out) {
  options.Check();
  ValidateRig(rig, "simulated rig");
  const Board board(BoardSpec::Parse(options.board));
  SimRandom random(options.seed);
  SimRandom pose_random = random.Fork(0);
  const std::vector<Rigid3> poses = MakeBoardPoses(rig, board, options, pose_random);

  EnsureWritableDirectory(out);
  EnsureWritableDirectory(out / "truth");
  std::vector<std::unique_ptr<FrameSink>> sinks;
  std::vector<Sensor> sensors;
  std::vector<PixelRays> rays;
  for (int i = 0; i < rig.size(); ++i) {
    const Camera& camera = rig.cameras[i];
    sinks.push_back(
        OpenTakeFrameSink(out, i, options.format, {camera.image_width, camera.image_height}, 1.0));
    sensors.emplace_back(camera, options.sensor);
    rays.emplace_back(camera);
  }

  CsvWriter pose_csv(out / "truth" / "board_poses.csv",
                     {"view", "rx", "ry", "rz", "tx_mm", "ty_mm", "tz_mm"});
  CsvWriter corner_csv(out / "truth" / "board_corners.csv",
                       {"view", "camera", "corner", "x_mm", "y_mm", "u_px", "v_px"});
  std::unique_ptr<ProgressBar> progress;
  if (options.show_progress) {
    progress = std::make_unique<ProgressBar>("simulate calibration",
                                             static_cast<int64_t>(poses.size()), "views");
  }
  for (size_t view = 0; view < poses.size(); ++view) {
    const Rigid3& rig_from_board = poses[view];
    const Eigen::Vector3d rotation = rig_from_board.RotationVector();
    pose_csv.AddRow({view, rotation.x(), rotation.y(), rotation.z(), rig_from_board.translation.x(),
                     rig_from_board.translation.y(), rig_from_board.translation.z()});
    for (int i = 0; i < rig.size(); ++i) {
      const Camera& camera = rig.cameras[i];
      // One generator per view and camera: the images do not depend on the order of rendering.
      SimRandom noise_random = random.Fork(1 + view * rig.size() + i);
      const cv::Mat radiance =
          RenderBoardRadiance(camera, rays[i], board, rig_from_board, options.lighting);
      sinks[i]->Write(sensors[i].Expose(radiance, noise_random));
      for (size_t c = 0; c < board.corners_in_board().size(); ++c) {
        const Eigen::Vector3d& corner = board.corners_in_board()[c];
        const Eigen::Vector2d pixel = *camera.Project(rig_from_board * corner);
        corner_csv.AddRow({view, i, c, corner.x(), corner.y(), pixel.x(), pixel.y()});
      }
    }
    if (progress) progress->Update(static_cast<int64_t>(view + 1));
  }
  if (progress) progress->Finish();
  for (auto& sink : sinks) sink->Close();
  pose_csv.Close();
  corner_csv.Close();
  WriteRig(rig, out / "truth" / "rig.yaml");
  WriteRig(rig, out / "rig.yaml");
  WriteFileAtomically(out / "board.yaml", [&](std::ostream& stream) {
    stream << "%YAML:1.0\n---\n"
           << "# The board of this calibration take (facecap simulate --preset calibration).\n"
           << "board: \"" << board.spec().text << "\"\n"
           << "views: " << poses.size() << "\n";
  });
}

}  // namespace facecap
