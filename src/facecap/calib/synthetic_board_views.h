#pragma once

// Synthetic board corners for the calibration tests: board poses in front of a known rig and
// their corners projected through it (Camera::Project, so with its distortion) plus Gaussian
// noise. Header-only: only tests include it.

#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "facecap/calib/board.h"
#include "facecap/calib/rig_calibration.h"
#include "facecap/geometry/rotation.h"

namespace facecap::testing {

// A board pose near `target_in_rig`: centre moved by up to `lateral_mm` sideways and up/down
// and `depth_mm` toward or away from the rig, tilted up to `tilt_deg` about its x and y axes and
// turned up to 25 deg about its normal.
inline Rigid3 RandomBoardPose(const BoardSpec& board, const Eigen::Vector3d& target_in_rig,
                              std::mt19937& random, double lateral_mm = 260, double depth_mm = 200,
                              double tilt_deg = 45) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double degree = std::numbers::pi / 180.0;
  const Eigen::Matrix3d rotation =
      RotationVectorToMatrix(Eigen::Vector3d(0, 0, 25 * degree * unit(random))) *
      RotationVectorToMatrix(Eigen::Vector3d(tilt_deg * degree * unit(random), 0, 0)) *
      RotationVectorToMatrix(Eigen::Vector3d(0, tilt_deg * degree * unit(random), 0));
  const std::vector<Eigen::Vector3d> corners = BoardCornersInBoard(board);
  const Eigen::Vector3d board_centre = 0.5 * (corners.front() + corners.back());
  const Eigen::Vector3d centre_in_rig =
      target_in_rig + Eigen::Vector3d(lateral_mm * unit(random), 0.75 * lateral_mm * unit(random),
                                      depth_mm * (unit(random) - 0.5));
  return Rigid3(rotation, centre_in_rig - rotation * board_centre);
}

// The corners `camera` sees at least `margin_px` inside its image, with N(0, noise_px) added to
// each coordinate; nullopt when fewer than `min_corners` are seen.
inline std::optional<BoardObservation> ProjectBoard(const Camera& camera,
                                                    const Rigid3& rig_from_board,
                                                    const std::vector<Eigen::Vector3d>& corners,
                                                    double noise_px, std::mt19937& random,
                                                    int min_corners, double margin_px = 3) {
  std::normal_distribution<double> noise(0.0, noise_px);
  BoardObservation seen;
  for (int id = 0; id < static_cast<int>(corners.size()); ++id) {
    const std::optional<Eigen::Vector2d> pixel = camera.Project(rig_from_board * corners[id]);
    if (!pixel || pixel->x() < margin_px || pixel->y() < margin_px ||
        pixel->x() > camera.image_width - 1 - margin_px ||
        pixel->y() > camera.image_height - 1 - margin_px) {
      continue;
    }
    seen.corner_ids.push_back(id);
    seen.corners_px.push_back(*pixel + Eigen::Vector2d(noise(random), noise(random)));
  }
  if (seen.size() < min_corners) return std::nullopt;
  return seen;
}

struct SyntheticBoardViews {
  std::vector<Rigid3> rig_from_board;
  std::vector<CameraBoardViews> cameras;
};

// `view_count` board poses, each kept only when every camera `sees(camera, view)` names sees at
// least `min_corners` corners (all of them when min_corners is the board's corner count); the
// other cameras get nullopt for that view.
inline SyntheticBoardViews MakeSyntheticBoardViews(
    const Rig& rig, const BoardSpec& board, const Eigen::Vector3d& target_in_rig, int view_count,
    double noise_px, int min_corners, unsigned seed,
    const std::function<bool(int camera, int view)>& sees = [](int, int) { return true; }) {
  std::mt19937 random(seed);
  const std::vector<Eigen::Vector3d> corners = BoardCornersInBoard(board);
  SyntheticBoardViews views;
  for (const Camera& camera : rig.cameras) {
    views.cameras.push_back({camera.name, camera.image_width, camera.image_height, {}, {}});
  }
  while (static_cast<int>(views.rig_from_board.size()) < view_count) {
    const int view = static_cast<int>(views.rig_from_board.size());
    const Rigid3 rig_from_board = RandomBoardPose(board, target_in_rig, random);
    std::vector<std::optional<BoardObservation>> seen(rig.size());
    bool all_seen = true;
    for (int c = 0; c < rig.size() && all_seen; ++c) {
      if (!sees(c, view)) continue;
      seen[c] =
          ProjectBoard(rig.cameras[c], rig_from_board, corners, noise_px, random, min_corners);
      all_seen = seen[c].has_value();
    }
    if (!all_seen) continue;
    views.rig_from_board.push_back(rig_from_board);
    for (int c = 0; c < rig.size(); ++c) {
      views.cameras[c].view_names.push_back(rig.cameras[c].name + "/" + std::to_string(view) +
                                            ".png");
      views.cameras[c].observations.push_back(seen[c]);
    }
  }
  return views;
}

}  // namespace facecap::testing
