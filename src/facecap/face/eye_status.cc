#include "facecap/face/eye_status.h"

#include <cmath>
#include <string>

#include "facecap/util/error.h"

namespace facecap {

std::string_view EyeStateName(EyeState state) {
  switch (state) {
    case EyeState::kOpen:
      return "open";
    case EyeState::kSemiOpen:
      return "semi-open";
    case EyeState::kClosed:
      return "closed";
  }
  return "open";
}

void EyeStatusOptions::Check() const {
  if (!(0.0 < closed_ratio && closed_ratio <= open_ratio && std::isfinite(open_ratio))) {
    throw BadInput("EyeStatusOptions: fields 'closed_ratio', 'open_ratio'",
                   "need 0 < closed_ratio <= open_ratio (got " + std::to_string(closed_ratio) +
                       ", " + std::to_string(open_ratio) + ")");
  }
}

EyeStatus ClassifyEye(double neutral_lid_distance_mm, double lid_distance_mm,
                      const EyeStatusOptions& options) {
  options.Check();
  if (!(neutral_lid_distance_mm > 0.0) || !std::isfinite(neutral_lid_distance_mm)) {
    throw BadInput("eye status: neutral lid distance",
                   "must be > 0 mm (got " + std::to_string(neutral_lid_distance_mm) + ")",
                   "check the layout's lid markers on the neutral face");
  }
  if (!(lid_distance_mm >= 0.0) || !std::isfinite(lid_distance_mm)) {
    throw BadInput("eye status: lid distance",
                   "must be finite and >= 0 mm (got " + std::to_string(lid_distance_mm) + ")");
  }
  EyeStatus status;
  status.ratio = lid_distance_mm / neutral_lid_distance_mm;
  // Compared as d_e' >= r d_e, the paper's form, so that a distance exactly at a threshold
  // falls where the paper puts it regardless of the division's rounding.
  status.state = lid_distance_mm >= options.open_ratio * neutral_lid_distance_mm ? EyeState::kOpen
                 : lid_distance_mm >= options.closed_ratio * neutral_lid_distance_mm
                     ? EyeState::kSemiOpen
                     : EyeState::kClosed;
  return status;
}

EyeStatus ClassifyEye(double neutral_lid_distance_mm, const Eigen::Vector3d& upper_lid,
                      const Eigen::Vector3d& lower_lid, const EyeStatusOptions& options) {
  return ClassifyEye(neutral_lid_distance_mm, (upper_lid - lower_lid).norm(), options);
}

}  // namespace facecap
