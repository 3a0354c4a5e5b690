#include "facecap/track/mouth_winding.h"

#include <cmath>
#include <string>

#include "facecap/geometry/convex_polygon.h"
#include "facecap/track/feature_order.h"
#include "facecap/util/error.h"

namespace facecap {

void MouthWindingOptions::Check() const {
  const std::string where = "mouth winding options";
  if (!(min_area_share >= 0) || !std::isfinite(min_area_share)) {
    throw BadInput(where + ": min_area_share",
                   "must be finite and >= 0 (0: any area the same way)");
  }
  if (!(min_neutral_area_mm2 > 0) || !std::isfinite(min_neutral_area_mm2)) {
    throw BadInput(where + ": min_neutral_area_mm2", "must be finite and > 0");
  }
  if (!(min_lip_gap_share >= 0) || !std::isfinite(min_lip_gap_share)) {
    throw BadInput(where + ": min_lip_gap_share",
                   "must be finite and >= 0 (0: any gap the same way up)");
  }
}

bool MouthKeepsItsWinding(std::span<const Eigen::Vector2d> now,
                          std::span<const Eigen::Vector2d> neutral, std::span<const int> lip_of,
                          const MouthWindingOptions& options) {
  if (now.size() != neutral.size() || (!lip_of.empty() && lip_of.size() != now.size())) {
    throw BadInput("mouth winding", std::to_string(now.size()) + " positions now, " +
                                        std::to_string(neutral.size()) + " neutral, " +
                                        std::to_string(lip_of.size()) + " lips");
  }
  if (!lip_of.empty() && !KeepsOrderUpAndDown(now, neutral, lip_of, options.min_lip_gap_share)) {
    return false;
  }
  if (now.size() < 3) return true;
  const double neutral_area = 0.5 * TwiceSignedArea(neutral);
  if (std::abs(neutral_area) < options.min_neutral_area_mm2) return true;
  return 0.5 * TwiceSignedArea(now) / neutral_area >= options.min_area_share;
}

}  // namespace facecap
