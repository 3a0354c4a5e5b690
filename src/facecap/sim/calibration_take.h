#pragma once

// The calibration preset of facecap simulate (issue 4, item 3): a planar board held in front of
// the rig in many poses, each seen whole by every camera, rendered with lens distortion, blur and
// noise, written as a take with the truth rig and board poses.
//
// Take folder: rig.yaml, board.yaml (the board spec), cam<i>/000000.png ... or cam<i>.mkv, and
// truth/rig.yaml, truth/board_poses.csv (view,rx,ry,rz,tx_mm,ty_mm,tz_mm: rig_from_board,
// rotation vector in radians), truth/board_corners.csv (view,camera,corner,x_mm,y_mm,u_px,v_px:
// every corner's board position and distorted projection).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "facecap/camera/rig.h"
#include "facecap/geometry/rigid3.h"
#include "facecap/io/take_folder.h"
#include "facecap/sim/board.h"
#include "facecap/sim/board_renderer.h"
#include "facecap/sim/random.h"
#include "facecap/sim/sensor.h"

namespace facecap {

struct CalibrationTakeOptions {
  std::string board = "checkerboard:9x6:25";
  int views = 24;
  uint64_t seed = 1;
  FrameFormat format = FrameFormat::kImages;
  // Where the cameras look (rig frame, mm). The board's pattern is centred on the viewing ray of
  // a pixel anywhere in one camera's image (each camera in turn), at that camera's distance to
  // this point scaled by [min_distance_scale, max_distance_scale].
  Eigen::Vector3d target_in_rig = Eigen::Vector3d(200, 0, 800);
  double min_distance_scale = 0.7;
  double max_distance_scale = 1.2;
  // Tilt of the board away from facing the rig, about its x and y axes, up to (deg).
  double max_tilt_deg = 45;
  // Every corner must project at least this far inside every image (px).
  double image_margin_px = 20;
  SensorOptions sensor;
  BoardLighting lighting;
  bool show_progress = true;

  void Check() const;
};

// `count` board poses (rig_from_board) with every corner inside every camera's image and the
// board's front towards every camera; throws facecap::Error (kBadInput) when the rig cannot see
// the board whole (cameras too far apart for this board and target).
std::vector<Rigid3> MakeBoardPoses(const Rig& rig, const Board& board,
                                   const CalibrationTakeOptions& options, SimRandom& random);

// Renders and writes the take into `out` (created when missing).
void WriteCalibrationTake(const Rig& rig, const CalibrationTakeOptions& options,
                          const std::filesystem::path& out);

}  // namespace facecap
