#include "facecap/track/knowledge_recovery.h"

#include "facecap/util/error.h"

namespace facecap {

void RecoveryOptions::Check() const {
  const std::string where = "recovery options";
  if (!(candidate_radius_mm > 0)) throw BadInput(where + ": candidate_radius_mm", "must be > 0");
  if (max_candidates < 2) throw BadInput(where + ": max_candidates", "must be >= 2");
  if (!(min_lip_angle_deg >= 0 && min_lip_angle_deg < 180)) {
    throw BadInput(where + ": min_lip_angle_deg", "must be in [0, 180)");
  }
}

EyeRecovery RecoverEyeLids(const Eigen::Vector3d&, const Eigen::Vector3d&,
                           std::span<const Eigen::Vector3d>, const RecoveryOptions&) {
  return {false, "the convex-polygon search is not wired yet", -1, -1};
}

MouthRecovery RecoverMouth(std::span<const Eigen::Vector3d>, const std::array<Eigen::Vector3d, 6>&,
                           const RecoveryOptions&) {
  MouthRecovery r;
  r.message = "the convex-polygon search is not wired yet";
  return r;
}

}  // namespace facecap
