#pragma once

// The muscle rig of paper section 5.1: Waters linear muscles, the jaw (mouth opening, the
// paper's muscle m+1) and two eyelids (not in the paper's solve; they make blinks). All points in
// the face frame, mm.
//
// Contraction vector layout (ContractionNames): one entry per linear muscle in rig order, then
// "mouth_open", "eyelid_left", "eyelid_right".

#include <Eigen/Core>
#include <string>
#include <vector>

namespace facecap {

// Waters (1987) linear muscle: a skin point p at distance D from the attachment, at angle mu from
// the muscle vector (attachment -> insertion), moves toward the attachment by
//   c * strength_mm * cos(mu / zone_angle * pi/2) * R(D),
// R(D) = cos((1 - D/Rs) pi/2) for D < Rs, cos((D - Rs)/(Rf - Rs) pi/2) for Rs <= D <= Rf,
// and not at all outside the zone (mu > zone_angle or D > Rf).
struct LinearMuscle {
  std::string name;
  Eigen::Vector3d attachment_mm = Eigen::Vector3d::Zero();  // On the bone: does not move.
  Eigen::Vector3d insertion_mm = Eigen::Vector3d::Zero();   // In the skin.
  double zone_angle_rad = 0.5;
  double falloff_start_mm = 30.0;  // Rs.
  double falloff_end_mm = 45.0;    // Rf.
  double strength_mm = 8.0;        // Largest displacement at contraction 1.
};

// Displacement of skin point p at unit contraction (linear in the contraction by construction).
Eigen::Vector3d WatersDisplacement(const LinearMuscle& muscle, const Eigen::Vector3d& p);

// WatersDisplacement of one muscle at many points, with the work that depends on the muscle
// alone done once. Most points a sequential deformation asks about lie outside the zone (on the
// default face 4 in 10 beyond Rf, and 4 in 5 of the rest outside its angle), and are turned
// away by the squared distance and the cosine of the angle, before the square root and the arc
// cosine are taken. Gives WatersDisplacement's values to the bit. Keeps a copy of the muscle's
// parameters.
class WatersField {
 public:
  explicit WatersField(const LinearMuscle& muscle);

  // Inline up to the tests that turn points away: those cost no call and no square root
  // (cos mu < t is along^2 < t^2 D^2 where along = D cos mu > 0 and t > 0).
  Eigen::Vector3d Displacement(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d to_point = p - attachment_mm_;
    const double distance2 = to_point.squaredNorm();
    if (distance2 > outside_distance2_) return Eigen::Vector3d::Zero();
    if (cos_zone_outside_ > 0.0) {
      const double along = to_point.dot(fibre_);
      if (along <= 0.0 || along * along < cos2_zone_outside_ * distance2) {
        return Eigen::Vector3d::Zero();
      }
    }
    return WithinReach(to_point, distance2);
  }

 private:
  // Displacement of the point at `to_point` from the attachment, |to_point|^2 = distance2.
  Eigen::Vector3d WithinReach(const Eigen::Vector3d& to_point, double distance2) const;

  Eigen::Vector3d attachment_mm_;
  Eigen::Vector3d fibre_;     // Unit, attachment -> insertion.
  double outside_distance2_;  // Above this squared distance a point is beyond Rf for certain.
  // Below this cosine of mu a point is outside the zone for certain; above it the arc cosine
  // decides, as in WatersDisplacement.
  double cos_zone_outside_;
  double cos2_zone_outside_;  // Its square, less a rounding margin.
  double zone_angle_rad_;
  double falloff_start_mm_;
  double falloff_end_mm_;
  double strength_mm_;
};

// Mouth opening: a rotation by c * max_angle_rad about the hinge axis, blended per point by
// weight w(p) in [0, 1]: 1 below the lip line on the lower face, 0 above it, changing within
// +-inner_blend_mm of the lip line between the lips and widening to +-outer_blend_mm beyond the
// mouth corners (a smooth transition on the cheeks), and fading out behind the hinge.
struct Jaw {
  Eigen::Vector3d hinge_mm = Eigen::Vector3d(0.0, -30.0, -8.0);
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // Positive rotation lowers the chin.
  double max_angle_rad = 0.35;
  double lip_line_y_mm = -68.0;
  double mouth_half_width_mm = 24.0;
  double inner_blend_mm = 0.35;
  double outer_blend_mm = 20.0;
  double back_fade_start_mm = -30.0;  // z where the weight starts to grow from 0.
  double back_fade_end_mm = 40.0;     // z from where it is 1.
};

double JawWeight(const Jaw& jaw, const Eigen::Vector3d& p);

// Eyelid closure: points around the eye turn about the eye's x axis through `center_mm`. In the
// eye's frame (q = p - center) a point at lateral offset x and angle phi = atan2(q_y, q_z) lies
// between the lid margins phi_lower(x) = -lower_margin_rad * e(x) and
// phi_upper(x) = upper_margin_rad * e(x), e(x) = sqrt(1 - (x / half_width_mm)^2). At closure 1
// the upper margin turns down to phi_lower + upper_meet * (phi_upper - phi_lower) and the lower
// margin up to phi_lower + lower_meet * (...); the lids follow with a smooth fall-off over
// upper_reach_rad above and lower_reach_rad below the margins, the eyeball between the margins
// is compressed between them, and everything fades out from radius fade_start_mm to fade_end_mm.
struct Eyelid {
  std::string name;
  Eigen::Vector3d center_mm = Eigen::Vector3d::Zero();
  double half_width_mm = 12.5;
  double upper_margin_rad = 0.42;
  double lower_margin_rad = 0.30;
  double upper_meet = 0.25;
  double lower_meet = 0.2;
  double upper_reach_rad = 1.0;
  double lower_reach_rad = 0.8;
  double fade_start_mm = 18.0;
  double fade_end_mm = 28.0;
};

// Lid margin angle about the eye's x axis at lateral offset x_in_eye from the eyeball centre:
// peak * sqrt(1 - (x/half_width)^2), zero at the canthi. The default head's generator places its
// margins with it, so closing the lids follows the margins the mesh has.
double LidMarginAngle(double peak_angle, double half_width, double x_in_eye);

// Rotation angle about the eye's x axis of point p at closure 1 (negative: down).
double EyelidAngle(const Eyelid& eyelid, const Eigen::Vector3d& p);

struct MuscleRig {
  std::vector<LinearMuscle> muscles;
  Jaw jaw;
  Eyelid eyelid_left;
  Eyelid eyelid_right;
};

// Entries of the contraction vector: muscles, then the mouth opening, then the two eyelids.
std::vector<std::string> ContractionNames(const MuscleRig& rig);
int ContractionCount(const MuscleRig& rig);
int MouthOpenIndex(const MuscleRig& rig);
int EyelidLeftIndex(const MuscleRig& rig);
int EyelidRightIndex(const MuscleRig& rig);

// Bounds the solver uses (section 5.1): muscles -0.25..1, mouth opening -0.01..1, eyelids 0..1.
Eigen::VectorXd ContractionLowerBounds(const MuscleRig& rig);
Eigen::VectorXd ContractionUpperBounds(const MuscleRig& rig);

// Throws facecap::Error (kBadInput) naming `where` and the muscle / field when a parameter is
// out of range (e.g. fall-off end < start, zone angle outside (0, pi/2]).
void CheckMuscleRig(const MuscleRig& rig, const std::string& where);

}  // namespace facecap
