#pragma once

// The performance a simulated take shows (issue 4, item 2): a neutral start, then happiness,
// surprise, anger and sadness, fast blinks, talking, and head rotation up to +-35 deg yaw,
// +-20 pitch, +-15 roll with translation up to +-60 mm; the stress preset adds fast head turns
// (peak >= 250 deg/s). Contractions and head pose are smooth functions of time, so motion blur
// can sample them between frames.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "facecap/geometry/rigid3.h"
#include "facecap/sim/performer.h"

namespace facecap {

struct PerformanceEvent {
  int frame = 0;
  std::string event;  // blink, fast_turn, occlusion, dark_camera, expression, talking
  std::string detail;
};

struct PerformanceOptions {
  double fps = 30;
  int frames = 300;
  bool stress = false;
  // Frames of neutral face and still head at the start (at least 10).
  int neutral_frames = 15;
  // Where the head's centre sits when the head is straight (rig frame, mm).
  Eigen::Vector3d target_in_rig = Eigen::Vector3d(200, 0, 800);

  void Check() const;
};

class Performance {
 public:
  Performance(const Performer& performer, const PerformanceOptions& options);

  double duration_s() const { return options_.frames / options_.fps; }
  // Contraction vector (the performer's contraction_names order) at time t.
  Eigen::VectorXd ContractionsAt(double t) const;
  // Head pose at time t: x_rig = R x_face + t. The straight head faces the cameras: face x
  // (subject's left) along rig +x, face y (up) along rig -y, face z (out of the face) along
  // rig -z, centred on target_in_rig.
  Rigid3 RigFromFaceAt(double t) const;
  // Head rotation rate at t, deg/s (for events and tests).
  double AngularSpeedDegPerS(double t) const;
  // Blinks, expressions, talking and fast turns, by frame.
  const std::vector<PerformanceEvent>& events() const { return events_; }

 private:
  struct Segment {
    std::string expression;
    double start_s, end_s;
  };
  // Yaw, pitch, roll (rad) and translation (mm, rig axes) of the head at t.
  void HeadMotion(double t, Eigen::Vector3d* angles, Eigen::Vector3d* translation) const;

  PerformanceOptions options_;
  std::vector<std::string> contraction_names_;
  std::vector<std::pair<std::string, Eigen::VectorXd>> expressions_;
  std::vector<Segment> segments_;
  std::vector<double> blink_starts_s_;
  double talk_start_s_ = 0, talk_end_s_ = 0;
  std::vector<double> fast_turn_starts_s_;
  int mouth_open_ = -1, eyelid_left_ = -1, eyelid_right_ = -1;
  double motion_start_s_ = 0;
  std::vector<PerformanceEvent> events_;
};

}  // namespace facecap
