#pragma once

// Scripted synthetic takes for the tracker's tests and benchmark: a plausible 50-marker face
// layout on an ellipsoid of 150 x 230 x 100 mm, a head pose and an expression per frame, and the
// reconstructed points a take would give (noise, hidden markers, spurious points, shuffled), with
// the truth kept beside them.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "facecap/geometry/rigid3.h"
#include "facecap/track/marker_template.h"

namespace facecap {

// 50 markers: 7 rigid (forehead, temples, nose bridge and tip), 4 per eye, the mouth hexagon,
// brows, cheeks, nasolabial folds, chin and jaw; neutral positions in the face frame (mm).
MarkerTemplate MakeTestTemplate();

// The face 800 mm in front of camera 0 and facing it: face x = rig x, face y = -rig y,
// face z = -rig z.
Rigid3 FrontalRigFromFace();

// The head turned by yaw (about the face's y), pitch (about x) and roll (about z), in degrees,
// and moved by translation_mm in the rig frame, from FrontalRigFromFace.
Rigid3 HeadPose(double yaw_deg, double pitch_deg, double roll_deg,
                const Eigen::Vector3d& translation_mm = Eigen::Vector3d::Zero());

// Expression weights, each 0 (neutral) to 1.
struct TestExpression {
  double mouth_open = 0;
  double smile = 0;
  double brow_raise = 0;
  double blink_left = 0;  // 1: the lids 3 mm apart (ratio 0.3, closed).
  double blink_right = 0;
};

// Every marker's displacement in the face frame under `expression`.
std::vector<Eigen::Vector3d> ExpressionDisplacements(const MarkerTemplate& layout,
                                                     const TestExpression& expression);

struct TakeScript {
  std::function<Rigid3(int frame)> rig_from_face = [](int) { return FrontalRigFromFace(); };
  std::function<TestExpression(int frame)> expression = [](int) { return TestExpression{}; };
  // Extra displacement of one marker in one frame (face frame), on top of the expression.
  std::function<Eigen::Vector3d(int marker, int frame)> extra_displacement;
  std::function<bool(int marker, int frame)> hidden;
  double noise_mm = 0.0;  // Per coordinate, Gaussian.
  int spurious_points = 0;
  // Spurious points keep at least this distance from every marker: closer, no tracker could
  // tell them apart.
  double spurious_clearance_mm = 6.0;
  uint32_t seed = 1;
};

struct ScriptedFrame {
  Rigid3 rig_from_face;
  std::vector<Eigen::Vector3d> truth_in_rig;  // Every marker, hidden or not.
  std::vector<bool> hidden;
  std::vector<Eigen::Vector3d> points_in_rig;  // Shuffled.
  std::vector<int> marker_of_point;            // -1 for a spurious point.
};

ScriptedFrame MakeScriptedFrame(const MarkerTemplate& layout, const TakeScript& script, int frame);

}  // namespace facecap
