#include "facecap/face/muscle_rig.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "facecap/util/error.h"

namespace facecap {
namespace {

double SmoothStep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

double LidMarginAngle(double peak_angle, double half_width, double x_in_eye) {
  const double u = x_in_eye / half_width;
  return u * u >= 1.0 ? 0.0 : peak_angle * std::sqrt(1.0 - u * u);
}

Eigen::Vector3d WatersDisplacement(const LinearMuscle& muscle, const Eigen::Vector3d& p) {
  return WatersField(muscle).Displacement(p);
}

WatersField::WatersField(const LinearMuscle& muscle)
    : attachment_mm_(muscle.attachment_mm),
      fibre_((muscle.insertion_mm - muscle.attachment_mm).normalized()),
      // acos is monotone: cos_mu below cos(zone) by more than its rounding has mu > zone.
      // sqrt is monotone: a squared distance above Rf^2 by more than its rounding has D > Rf.
      outside_distance2_(muscle.falloff_end_mm * muscle.falloff_end_mm * (1.0 + 1e-9)),
      cos_zone_outside_(std::cos(muscle.zone_angle_rad) - 1e-9),
      cos2_zone_outside_(cos_zone_outside_ * cos_zone_outside_ * (1.0 - 1e-12)),
      zone_angle_rad_(muscle.zone_angle_rad),
      falloff_start_mm_(muscle.falloff_start_mm),
      falloff_end_mm_(muscle.falloff_end_mm),
      strength_mm_(muscle.strength_mm) {}

Eigen::Vector3d WatersField::WithinReach(const Eigen::Vector3d& to_point, double distance2) const {
  const double distance = std::sqrt(distance2);
  if (distance <= 0.0 || distance > falloff_end_mm_) return Eigen::Vector3d::Zero();
  const double cos_mu = std::clamp(to_point.dot(fibre_) / distance, -1.0, 1.0);
  const double mu = std::acos(cos_mu);
  if (mu >= zone_angle_rad_) return Eigen::Vector3d::Zero();
  const double angular = std::cos(mu / zone_angle_rad_ * M_PI_2);
  const double rs = falloff_start_mm_;
  const double rf = falloff_end_mm_;
  const double radial = distance < rs ? std::cos((1.0 - distance / rs) * M_PI_2)
                                      : std::cos((distance - rs) / (rf - rs) * M_PI_2);
  return -strength_mm_ * angular * radial / distance * to_point;
}

double JawWeight(const Jaw& jaw, const Eigen::Vector3d& p) {
  const double below_lip = jaw.lip_line_y_mm - p.y();
  const double lateral = std::abs(p.x());
  // The band starts widening 12 mm inside the corners and reaches its full width 18 mm beyond
  // them: the lower lip's margin then tapers toward the corners it shares with the upper lip, so
  // that no triangle beside a corner turns over when the jaw drops the lower lip (a narrower
  // taper folded them over once the mouth slit lay on the lip line).
  const double inner_edge = jaw.mouth_half_width_mm - 12.0;
  const double half_band =
      jaw.inner_blend_mm + (jaw.outer_blend_mm - jaw.inner_blend_mm) *
                               SmoothStep(inner_edge, inner_edge + 30.0, lateral);
  return SmoothStep(-half_band, half_band, below_lip) *
         SmoothStep(jaw.back_fade_start_mm, jaw.back_fade_end_mm, p.z());
}

double EyelidAngle(const Eyelid& eyelid, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p - eyelid.center_mm;
  if (q.z() <= 0.0 || std::abs(q.x()) >= eyelid.half_width_mm) return 0.0;
  const double phi = std::atan2(q.y(), q.z());
  const double upper = LidMarginAngle(eyelid.upper_margin_rad, eyelid.half_width_mm, q.x());
  const double lower = -LidMarginAngle(eyelid.lower_margin_rad, eyelid.half_width_mm, q.x());
  const double span = upper - lower;
  const double upper_turn = lower + eyelid.upper_meet * span - upper;  // <= 0.
  const double lower_turn = eyelid.lower_meet * span;                  // >= 0.
  double angle;
  if (phi >= upper) {
    angle = upper_turn * (1.0 - SmoothStep(0.0, eyelid.upper_reach_rad, phi - upper));
  } else if (phi <= lower) {
    angle = lower_turn * (1.0 - SmoothStep(0.0, eyelid.lower_reach_rad, lower - phi));
  } else {
    const double t = (phi - lower) / span;
    angle = lower_turn + t * (upper_turn - lower_turn);
  }
  return angle * (1.0 - SmoothStep(eyelid.fade_start_mm, eyelid.fade_end_mm, q.norm()));
}

std::vector<std::string> ContractionNames(const MuscleRig& rig) {
  std::vector<std::string> names;
  for (const LinearMuscle& muscle : rig.muscles) names.push_back(muscle.name);
  names.push_back("mouth_open");
  names.push_back("eyelid_left");
  names.push_back("eyelid_right");
  return names;
}

int ContractionCount(const MuscleRig& rig) { return static_cast<int>(rig.muscles.size()) + 3; }
int MouthOpenIndex(const MuscleRig& rig) { return static_cast<int>(rig.muscles.size()); }
int EyelidLeftIndex(const MuscleRig& rig) { return static_cast<int>(rig.muscles.size()) + 1; }
int EyelidRightIndex(const MuscleRig& rig) { return static_cast<int>(rig.muscles.size()) + 2; }

Eigen::VectorXd ContractionLowerBounds(const MuscleRig& rig) {
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(ContractionCount(rig), -0.25);
  lower[MouthOpenIndex(rig)] = -0.01;
  lower[EyelidLeftIndex(rig)] = 0.0;
  lower[EyelidRightIndex(rig)] = 0.0;
  return lower;
}

Eigen::VectorXd ContractionUpperBounds(const MuscleRig& rig) {
  return Eigen::VectorXd::Ones(ContractionCount(rig));
}

void CheckMuscleRig(const MuscleRig& rig, const std::string& where) {
  std::set<std::string> names = {"mouth_open", "eyelid_left", "eyelid_right"};
  for (const LinearMuscle& m : rig.muscles) {
    const std::string at = where + ": muscle '" + m.name + "'";
    if (m.name.empty()) throw BadInput(where + ": muscle", "has no name");
    if (!names.insert(m.name).second) {
      throw BadInput(at, "name is used twice (or is a reserved contraction name)",
                     "give every muscle a unique name");
    }
    if ((m.insertion_mm - m.attachment_mm).norm() <= 0.0) {
      throw BadInput(at + ": field 'insertion_mm'", "coincides with the attachment");
    }
    if (!(m.zone_angle_rad > 0.0 && m.zone_angle_rad <= M_PI_2)) {
      throw BadInput(at + ": field 'zone_angle_rad'",
                     "must be in (0, pi/2], got " + std::to_string(m.zone_angle_rad));
    }
    if (!(m.falloff_start_mm > 0.0)) {
      throw BadInput(at + ": field 'falloff_start_mm'", "must be > 0");
    }
    if (!(m.falloff_end_mm > m.falloff_start_mm)) {
      throw BadInput(at + ": field 'falloff_end_mm'",
                     "must be greater than falloff_start_mm (" + std::to_string(m.falloff_end_mm) +
                         " <= " + std::to_string(m.falloff_start_mm) + ")",
                     "the fall-off runs from start to end, away from the attachment");
    }
    if (!(m.strength_mm > 0.0)) throw BadInput(at + ": field 'strength_mm'", "must be > 0");
  }
  if (rig.jaw.axis.norm() <= 0.0) throw BadInput(where + ": jaw: field 'axis'", "is zero");
  if (!(rig.jaw.max_angle_rad > 0.0 && rig.jaw.max_angle_rad < 1.0)) {
    throw BadInput(where + ": jaw: field 'max_angle_rad'", "must be in (0, 1)");
  }
  if (!(rig.jaw.inner_blend_mm > 0.0 && rig.jaw.outer_blend_mm >= rig.jaw.inner_blend_mm)) {
    throw BadInput(where + ": jaw", "needs 0 < inner_blend_mm <= outer_blend_mm");
  }
  if (!(rig.jaw.back_fade_end_mm > rig.jaw.back_fade_start_mm)) {
    throw BadInput(where + ": jaw", "needs back_fade_end_mm > back_fade_start_mm");
  }
  for (const Eyelid* lid : {&rig.eyelid_left, &rig.eyelid_right}) {
    const std::string at = where + ": eyelid '" + lid->name + "'";
    if (!(lid->half_width_mm > 0.0 && lid->upper_margin_rad > 0.0 && lid->lower_margin_rad > 0.0 &&
          lid->upper_reach_rad > 0.0 && lid->lower_reach_rad > 0.0)) {
      throw BadInput(at, "half_width_mm, margins and reaches must be > 0");
    }
    if (!(lid->lower_meet >= 0.0 && lid->lower_meet < lid->upper_meet && lid->upper_meet <= 1.0)) {
      throw BadInput(at, "needs 0 <= lower_meet < upper_meet <= 1");
    }
    if (!(lid->fade_end_mm > lid->fade_start_mm)) {
      throw BadInput(at, "needs fade_end_mm > fade_start_mm");
    }
  }
}

}  // namespace facecap
