#pragma once

// Motion parameters and prediction (NOTES.md 4.1-4.2, Eq. 2): from the three previous frames
// s_{k-2}, s_{k-1}, s_k, a cycle time t apart, a velocity v and an acceleration
// a = (s_k - 2 s_{k-1} + s_{k-2}) / t^2, and the prediction S = S_0 + v h + a h^2 / 2 at a
// horizon h (h = t for the next frame), with S_0 = s_k. Applied to each marker's displacement
// in the face frame and to the head pose.
//
// The paper's velocity (s_k - s_{k-1}) / t is the velocity half a cycle back; with it Eq. 2
// lags by a t^2 / 2 on every prediction of a constantly accelerating marker. The default here
// is the velocity at frame k from the same three frames, (3 s_k - 4 s_{k-1} + s_{k-2}) / (2 t),
// which makes Eq. 2 exact for constant acceleration; the paper's is kept as an option.

#include <Eigen/Core>
#include <span>
#include <string>

#include "facecap/geometry/rigid3.h"
#include "facecap/util/error.h"

namespace facecap {

enum class VelocityEstimate {
  kAtLatestFrame,  // (3 s_k - 4 s_{k-1} + s_{k-2}) / (2 t): Eq. 2 exact for constant a.
  kPaper,          // (s_k - s_{k-1}) / t, as the paper writes it.
};

struct MotionModelOptions {
  double cycle_time_s = 1.0 / 30.0;  // t: the time between two frames.
  VelocityEstimate velocity = VelocityEstimate::kAtLatestFrame;

  void Check() const;  // Throws facecap::Error (kBadInput) unless cycle_time_s > 0.
};

// Motion of a vector quantity (a marker's displacement, Eigen::Vector3d, or all of them stacked,
// Eigen::VectorXd).
template <typename Vector>
struct VectorMotion {
  Vector position;      // s_k.
  Vector velocity;      // Per second.
  Vector acceleration;  // Per second squared.
  int frames_used = 0;  // 3: Eq. 2; 2: constant velocity; 1: constant position.

  // Eq. 2: S = s_k + v h + a h^2 / 2.
  Vector Predict(double horizon_s) const {
    return position + horizon_s * velocity + (0.5 * horizon_s * horizon_s) * acceleration;
  }
};

// Motion parameters of Eq. 2 from `history` (oldest first; its last three entries are used).
// With two entries: constant velocity; with one: constant position. Throws facecap::Error
// (kBadInput) when the history is empty or the options are invalid.
template <typename Vector>
VectorMotion<Vector> EstimateVectorMotion(std::span<const Vector> history,
                                          const MotionModelOptions& options = {}) {
  options.Check();
  if (history.empty()) throw BadInput("motion model", "the history is empty");
  const double t = options.cycle_time_s;
  const size_t k = history.size() - 1;
  VectorMotion<Vector> motion;
  motion.position = history[k];
  motion.velocity = 0.0 * history[k];
  motion.acceleration = 0.0 * history[k];
  motion.frames_used = history.size() >= 3 ? 3 : static_cast<int>(history.size());
  if (motion.frames_used == 2) {
    motion.velocity = (history[k] - history[k - 1]) / t;
  } else if (motion.frames_used == 3) {
    motion.acceleration = (history[k] - 2.0 * history[k - 1] + history[k - 2]) / (t * t);
    motion.velocity =
        options.velocity == VelocityEstimate::kPaper
            ? Vector((history[k] - history[k - 1]) / t)
            : Vector((3.0 * history[k] - 4.0 * history[k - 1] + history[k - 2]) / (2.0 * t));
  }
  return motion;
}

// Motion of a pose b_from_a (the head pose rig_from_face). Rotation is handled through the
// rotation vectors of the relative rotations between frames, omega_k = log(R_k R_{k-1}^T), in
// frame b; translation as a vector. The finite differences of Eq. 2 apply to those increments,
// which makes the prediction exact for rotation about a fixed axis with constant angular
// acceleration together with constantly accelerating translation.
struct PoseMotion {
  Rigid3 pose;                           // s_k.
  Eigen::Vector3d angular_velocity;      // rad/s, in frame b.
  Eigen::Vector3d angular_acceleration;  // rad/s^2, in frame b.
  Eigen::Vector3d velocity;              // Of the translation, per second.
  Eigen::Vector3d acceleration;          // Of the translation, per second squared.
  int frames_used = 0;

  // Eq. 2 for both parts: R = exp(w h + dw h^2 / 2) R_k, t = t_k + v h + a h^2 / 2.
  Rigid3 Predict(double horizon_s) const;
};

// Motion parameters of Eq. 2 for poses, `history` oldest first, as EstimateVectorMotion.
PoseMotion EstimatePoseMotion(std::span<const Rigid3> history,
                              const MotionModelOptions& options = {});

}  // namespace facecap
