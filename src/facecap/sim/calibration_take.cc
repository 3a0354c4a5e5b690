#include "facecap/sim/calibration_take.h"

#include <cmath>
#include <limits>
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
  ParseBoardSpec(board);
  if (views < 1 || views > 1000) throw BadInput("--views", "must be in [1, 1000]");
  if (!(max_tilt_deg >= 0 && max_tilt_deg < 70))
    throw BadInput("max_tilt_deg", "must be in [0, 70)");
  if (!(min_distance_scale > 0 && max_distance_scale >= min_distance_scale))
    throw BadInput("distance scales", "need 0 < min_distance_scale <= max_distance_scale");
  if (!(target_in_rig.z() > 0))
    throw BadInput("target_in_rig", "must lie in front of the rig (z > 0)");
  sensor.Check();
  lighting.Check();
}

namespace {

Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// Whether the board's front is towards `camera`, at least 25 degrees from grazing so that every
// corner is well defined (a board seen from behind would show a mirrored pattern).
bool FacesCamera(const Camera& camera, const Board& board, const Rigid3& rig_from_board) {
  const Eigen::Vector3d normal_in_rig = rig_from_board.rotation.col(2);
  const double front = board.front_is_negative_z() ? -1 : 1;
  const Eigen::Vector3d to_camera =
      (camera.CenterInRig() - rig_from_board.translation).normalized();
  return front * normal_in_rig.dot(to_camera) >= std::sin(25.0 * std::numbers::pi / 180);
}

// Whether every corner of the pattern projects at least `margin_px` inside the image.
bool PatternInsideImage(const Camera& camera, const Board& board, const Rigid3& rig_from_board,
                        double margin_px) {
  for (const Eigen::Vector3d& corner : board.corners_in_board()) {
    const std::optional<Eigen::Vector2d> pixel = camera.Project(rig_from_board * corner);
    if (!pixel || pixel->x() < margin_px || pixel->y() < margin_px ||
        pixel->x() > camera.image_width - 1 - margin_px ||
        pixel->y() > camera.image_height - 1 - margin_px) {
      return false;
    }
  }
  return true;
}

}  // namespace

// The board turned by `rotation` with its pattern centred on the viewing ray of `aim_pixel` of
// `camera`, `distance_mm` from the camera.
Rigid3 BoardOnRay(const Camera& camera, const Eigen::Vector2d& aim_pixel, double distance_mm,
                  const Eigen::Matrix3d& rotation, const Eigen::Vector3d& pattern_centre) {
  const Eigen::Vector3d centre_in_rig =
      camera.CenterInRig() + distance_mm * camera.PixelToRayInRig(aim_pixel);
  return Rigid3(rotation, centre_in_rig - rotation * pattern_centre);
}

// The board slid along the image (its centre's ray turned, distance and rotation kept) until its
// pattern's outermost corners lie `margin_px` inside the image edges nearest `image_corner`: a
// board pushed into one corner of the image. A few steps suffice, the image of the pattern
// moving almost rigidly with its centre.
Rigid3 BoardIntoImageCorner(const Camera& camera, const Board& board,
                            const Eigen::Vector2d& image_corner, double margin_px,
                            double distance_mm, const Eigen::Matrix3d& rotation,
                            const Eigen::Vector3d& pattern_centre) {
  const Eigen::Vector2d image_centre(0.5 * (camera.image_width - 1),
                                     0.5 * (camera.image_height - 1));
  const Eigen::Vector2d towards_corner = (image_corner - image_centre).cwiseSign();
  const Eigen::Vector2d wanted_extreme = image_corner - margin_px * towards_corner;
  Eigen::Vector2d aim_pixel = image_centre;
  Rigid3 rig_from_board = BoardOnRay(camera, aim_pixel, distance_mm, rotation, pattern_centre);
  for (int step = 0; step < 4; ++step) {
    // Along each image axis, the pattern's farthest reach towards the image corner.
    Eigen::Vector2d extreme = -std::numeric_limits<double>::infinity() * Eigen::Vector2d::Ones();
    for (const Eigen::Vector3d& corner : board.corners_in_board()) {
      const std::optional<Eigen::Vector2d> pixel = camera.Project(rig_from_board * corner);
      if (!pixel) return rig_from_board;  // Behind the camera: rejected by the caller.
      extreme = extreme.cwiseMax(pixel->cwiseProduct(towards_corner));
    }
    aim_pixel += wanted_extreme - extreme.cwiseProduct(towards_corner);
    rig_from_board = BoardOnRay(camera, aim_pixel, distance_mm, rotation, pattern_centre);
  }
  return rig_from_board;
}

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
  constexpr int kAttempts = 4000;
  std::vector<Rigid3> poses;
  for (int view = 0; view < options.views; ++view) {
    // Two kinds of views, each aimed at one camera, the cameras in turn. Every third view is
    // seen whole by every camera: these tie the cameras' poses together. The others push the
    // pattern into one corner of one camera's image (for each camera the four corners in turn),
    // where the lens distorts most and a distortion model fitted nearer the centre strays
    // farthest; the other cameras see them in part or not at all, as a board waved in front of
    // a real rig is seen.
    const bool shared = view % 3 == 0;
    const int index_of_kind = shared ? view / 3 : view - view / 3 - 1;
    const int aim = index_of_kind % rig.size();
    const Camera& aim_camera = rig.cameras[aim];
    const int corner_index = (index_of_kind / rig.size()) % 4;
    const Eigen::Vector2d image_corner((corner_index % 2) * (aim_camera.image_width - 1.0),
                                       (corner_index / 2) * (aim_camera.image_height - 1.0));
    const double target_distance = (options.target_in_rig - aim_camera.CenterInRig()).norm();
    bool found = false;
    for (int attempt = 0; attempt < kAttempts && !found; ++attempt) {
      // Tilts alternate in sign between views of each kind so that the set spans both
      // directions about both axes (what Zhang's method needs to pin down the focal length).
      const double sign_x = index_of_kind % 2 == 0 ? 1 : -1;
      const double sign_y = (index_of_kind / 2) % 2 == 0 ? 1 : -1;
      const double tilt_x = sign_x * random.Uniform(0.35, 1.0) * tilt;
      const double tilt_y = sign_y * random.Uniform(0.35, 1.0) * tilt;
      const double roll = random.Uniform(-20, 20) * std::numbers::pi / 180;
      // Shared views are tilted from facing the rig; corner views from facing their camera, as
      // a board is shown to one camera.
      const Eigen::Matrix3d base =
          shared ? Eigen::Matrix3d(Eigen::Matrix3d::Identity())
                 : Eigen::Matrix3d(aim_camera.cam_from_rig.rotation.transpose());
      const Eigen::Matrix3d rotation = base * AxisRotation(Eigen::Vector3d::UnitX(), tilt_x) *
                                       AxisRotation(Eigen::Vector3d::UnitY(), tilt_y) *
                                       AxisRotation(Eigen::Vector3d::UnitZ(), roll) * facing;
      const double distance =
          target_distance * random.Uniform(options.min_distance_scale, options.max_distance_scale);
      Rigid3 rig_from_board;
      if (shared) {
        // Anywhere in the aimed-at camera's image at first, nearer its centre as attempts fail,
        // so that a rig whose cameras overlap little still gets its views.
        const double spread = 1.0 - static_cast<double>(attempt) / kAttempts;
        const Eigen::Vector2d aim_pixel(
            0.5 * (aim_camera.image_width - 1) * (1 + spread * random.Uniform(-1, 1)),
            0.5 * (aim_camera.image_height - 1) * (1 + spread * random.Uniform(-1, 1)));
        rig_from_board = BoardOnRay(aim_camera, aim_pixel, distance, rotation, pattern_centre);
      } else {
        // Up to 10 px short of the margin: not every board is held exactly into the corner.
        const double margin = options.image_margin_px + random.Uniform(0, 10);
        rig_from_board = BoardIntoImageCorner(aim_camera, board, image_corner, margin, distance,
                                              rotation, pattern_centre);
      }
      bool seen = true;
      for (int c = 0; c < rig.size() && seen; ++c) {
        const Camera& camera = rig.cameras[c];
        seen = FacesCamera(camera, board, rig_from_board) &&
               (!(shared || c == aim) ||
                PatternInsideImage(camera, board, rig_from_board, options.image_margin_px));
      }
      if (seen) {
        poses.push_back(rig_from_board);
        found = true;
      }
    }
    if (!found) {
      throw BadInput("--board '" + board.spec().ToString() + "'",
                     shared ? "no pose found in which every camera of the rig sees the whole board"
                            : "no pose found in which camera '" + aim_camera.name +
                                  "' sees the whole board facing it",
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
  const Board board(ParseBoardSpec(options.board));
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
           << "board: \"" << board.spec().ToString() << "\"\n"
           << "views: " << poses.size() << "\n";
  });
}

}  // namespace facecap
