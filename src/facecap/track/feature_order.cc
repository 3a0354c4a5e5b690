#include "facecap/track/feature_order.h"

#include <string>

#include "facecap/util/error.h"

namespace facecap {

bool KeepsOrderUpAndDown(std::span<const Eigen::Vector2d> now,
                         std::span<const Eigen::Vector2d> neutral, std::span<const int> side_of,
                         double min_gap_share) {
  if (now.size() != neutral.size() || side_of.size() != now.size()) {
    throw BadInput("order up and down", std::to_string(now.size()) + " positions now, " +
                                            std::to_string(neutral.size()) + " neutral, " +
                                            std::to_string(side_of.size()) + " sides");
  }
  for (size_t i = 0; i < now.size(); ++i) {
    for (size_t j = i + 1; j < now.size(); ++j) {
      if (side_of[i] * side_of[j] != -1) continue;
      const double neutral_gap = neutral[i].y() - neutral[j].y();
      if (!((now[i].y() - now[j].y()) / neutral_gap >= min_gap_share)) return false;
    }
  }
  return true;
}

}  // namespace facecap
