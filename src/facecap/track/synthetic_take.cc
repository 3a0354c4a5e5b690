#include "facecap/track/synthetic_take.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "facecap/geometry/rotation.h"

namespace facecap {
namespace {

constexpr double kSemiAxisX = 75.0, kSemiAxisY = 115.0, kSemiAxisZ = 50.0;

// A point on the ellipsoid's front at (x, y), raised by dz out of the face.
Eigen::Vector3d OnFace(double x, double y, double dz = 0.0) {
  const double s = 1.0 - (x * x) / (kSemiAxisX * kSemiAxisX) - (y * y) / (kSemiAxisY * kSemiAxisY);
  return {x, y, kSemiAxisZ * std::sqrt(std::max(s, 0.0)) + dz};
}

double Radians(double degrees) { return degrees * M_PI / 180.0; }

}  // namespace

MarkerTemplate MakeTestTemplate() {
  MarkerTemplate layout;
  const auto add = [&](std::string name, std::string group, MarkerRole role, double x, double y,
                       double dz = 0.0) {
    layout.markers.push_back({std::move(name), std::move(group), role, OnFace(x, y, dz)});
  };
  const MarkerRole none = MarkerRole::kNone;
  add("forehead_left", "rigid", none, 30, 60);
  add("forehead_centre", "rigid", none, 0, 70);
  add("forehead_right", "rigid", none, -30, 60);
  add("temple_left", "rigid", none, 62, 25);
  add("temple_right", "rigid", none, -62, 25);
  add("nose_bridge", "rigid", none, 0, 12, 4);
  add("nose_tip", "rigid", none, 0, -28, 20);
  for (const double side : {1.0, -1.0}) {
    const std::string group = side > 0 ? "eye_left" : "eye_right";
    add(group + "_inner", group, MarkerRole::kInnerCanthus, side * 14, 0);
    add(group + "_outer", group, MarkerRole::kOuterCanthus, side * 44, 0);
    add(group + "_upper", group, MarkerRole::kUpperLid, side * 29, 5);
    add(group + "_lower", group, MarkerRole::kLowerLid, side * 29, -5);
  }
  add("mouth_upper_left", "mouth", MarkerRole::kMouthA, 9, -55);
  add("mouth_upper_right", "mouth", MarkerRole::kMouthB, -9, -55);
  add("mouth_corner_right", "mouth", MarkerRole::kMouthC, -25, -62);
  add("mouth_lower_right", "mouth", MarkerRole::kMouthD, -9, -69);
  add("mouth_lower_left", "mouth", MarkerRole::kMouthE, 9, -69);
  add("mouth_corner_left", "mouth", MarkerRole::kMouthF, 25, -62);
  for (const double side : {1.0, -1.0}) {
    const std::string suffix = side > 0 ? "_left" : "_right";
    add("brow_inner" + suffix, "brow" + suffix, none, side * 15, 22);
    add("brow_middle" + suffix, "brow" + suffix, none, side * 32, 27);
    add("brow_outer" + suffix, "brow" + suffix, none, side * 50, 22);
    add("cheek_upper" + suffix, "cheek" + suffix, none, side * 55, -8);
    add("cheek_middle" + suffix, "cheek" + suffix, none, side * 40, -25);
    add("cheek_lower" + suffix, "cheek" + suffix, none, side * 50, -45);
    add("nasolabial_upper" + suffix, "nasolabial" + suffix, none, side * 20, -40);
    add("nasolabial_lower" + suffix, "nasolabial" + suffix, none, side * 30, -52);
    add("nose_side" + suffix, "nose", none, side * 14, -24, 6);
    add("jaw_upper" + suffix, "jaw", none, side * 60, -50);
    add("jaw_lower" + suffix, "jaw", none, side * 50, -72);
    add("chin" + suffix, "chin", none, side * 20, -85);
    add("forehead_low" + suffix, "forehead", none, side * 15, 42);
  }
  add("philtrum", "lip", none, 0, -45);
  add("chin_centre", "chin", none, 0, -90);
  add("forehead_low_centre", "forehead", none, 0, 46);
  return layout;
}

Rigid3 FrontalRigFromFace() {
  return Rigid3(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(),
                Eigen::Vector3d(0, 0, 800));
}

Rigid3 HeadPose(double yaw_deg, double pitch_deg, double roll_deg,
                const Eigen::Vector3d& translation_mm) {
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(Radians(yaw_deg), Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(Radians(pitch_deg), Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(Radians(roll_deg), Eigen::Vector3d::UnitZ()))
                                   .toRotationMatrix();
  const Rigid3 frontal = FrontalRigFromFace();
  return Rigid3(frontal.rotation * turn, frontal.translation + translation_mm);
}

std::vector<Eigen::Vector3d> ExpressionDisplacements(const MarkerTemplate& layout,
                                                     const TestExpression& expression) {
  std::vector<Eigen::Vector3d> displacements(layout.size(), Eigen::Vector3d::Zero());
  for (int m = 0; m < layout.size(); ++m) {
    const TemplateMarker& marker = layout.markers[m];
    const double side = marker.neutral_in_face.x() >= 0 ? 1.0 : -1.0;
    Eigen::Vector3d& d = displacements[m];
    switch (marker.role) {
      case MarkerRole::kMouthA:
      case MarkerRole::kMouthB:
        d += Eigen::Vector3d(0, 1.0, 0) * expression.mouth_open +
             Eigen::Vector3d(side * 1.5, 1.5, 0) * expression.smile;
        break;
      case MarkerRole::kMouthC:
      case MarkerRole::kMouthF:
        d += Eigen::Vector3d(0, -5.0, 0) * expression.mouth_open +
             Eigen::Vector3d(side * 5.0, 4.0, -1.0) * expression.smile;
        break;
      case MarkerRole::kMouthD:
      case MarkerRole::kMouthE:
        d += Eigen::Vector3d(0, -12.0, -1.0) * expression.mouth_open +
             Eigen::Vector3d(side * 1.5, 1.0, 0) * expression.smile;
        break;
      case MarkerRole::kUpperLid:
        d.y() -= 4.5 * (side > 0 ? expression.blink_left : expression.blink_right);
        break;
      case MarkerRole::kLowerLid:
        d.y() += 2.5 * (side > 0 ? expression.blink_left : expression.blink_right);
        break;
      default:
        break;
    }
    if (marker.group == "chin") d.y() -= 12.0 * expression.mouth_open;
    if (marker.name.starts_with("jaw_lower")) d.y() -= 8.0 * expression.mouth_open;
    if (marker.group.starts_with("brow")) d.y() += 5.0 * expression.brow_raise;
    if (marker.group.starts_with("cheek") || marker.group.starts_with("nasolabial")) {
      d += Eigen::Vector3d(side * 2.0, 3.0, 1.0) * expression.smile;
    }
  }
  return displacements;
}

ScriptedFrame MakeScriptedFrame(const MarkerTemplate& layout, const TakeScript& script, int frame) {
  std::mt19937 random(script.seed * 7919u + static_cast<uint32_t>(frame));
  std::normal_distribution<double> noise(0.0, 1.0);
  ScriptedFrame result;
  result.rig_from_face = script.rig_from_face(frame);
  const std::vector<Eigen::Vector3d> displacements =
      ExpressionDisplacements(layout, script.expression(frame));
  std::vector<Eigen::Vector3d> points;
  std::vector<int> markers;
  for (int m = 0; m < layout.size(); ++m) {
    Eigen::Vector3d in_face = layout.markers[m].neutral_in_face + displacements[m];
    if (script.extra_displacement) in_face += script.extra_displacement(m, frame);
    result.truth_in_rig.push_back(result.rig_from_face * in_face);
    const bool hidden = script.hidden && script.hidden(m, frame);
    result.hidden.push_back(hidden);
    if (hidden) continue;
    points.push_back(result.truth_in_rig.back() + script.noise_mm * Eigen::Vector3d(noise(random),
                                                                                    noise(random),
                                                                                    noise(random)));
    markers.push_back(m);
  }
  // Spurious points on and in front of the face, away from every marker.
  std::uniform_real_distribution<double> x_range(-60, 60), y_range(-95, 70), z_range(-3, 15);
  for (int added = 0, tries = 0; added < script.spurious_points && tries < 10000; ++tries) {
    const Eigen::Vector3d in_rig =
        result.rig_from_face *
        (OnFace(x_range(random), y_range(random)) + Eigen::Vector3d(0, 0, z_range(random)));
    bool clear = true;
    for (const Eigen::Vector3d& truth : result.truth_in_rig) {
      clear = clear && (truth - in_rig).norm() >= script.spurious_clearance_mm;
    }
    if (!clear) continue;
    points.push_back(in_rig);
    markers.push_back(-1);
    ++added;
  }
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), random);
  for (const int i : order) {
    result.points_in_rig.push_back(points[i]);
    result.marker_of_point.push_back(markers[i]);
  }
  return result;
}

}  // namespace facecap
