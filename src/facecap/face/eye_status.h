#pragma once

// Eye status (NOTES.md 5.2): how far an eye is open, from the distance between its two lid
// markers relative to the same distance on the neutral face.

#include <Eigen/Core>
#include <string_view>

namespace facecap {

enum class EyeState { kOpen, kSemiOpen, kClosed };

// "open", "semi-open", "closed": the spelling of eyes.csv, in the result and in the truth.
std::string_view EyeStateName(EyeState state);

struct EyeStatusOptions {
  double open_ratio = 0.8;    // d_e' >= open_ratio d_e: open.
  double closed_ratio = 0.6;  // d_e' < closed_ratio d_e: closed; between: semi-open.

  void Check() const;  // Throws facecap::Error (kBadInput) unless 0 < closed <= open.
};

struct EyeStatus {
  EyeState state = EyeState::kOpen;
  double ratio = 1.0;  // d_e' / d_e.
};

// Paper's rule (NOTES.md 5.2): open when d_e' >= 0.8 d_e, semi-open when 0.6 d_e <= d_e' <
// 0.8 d_e, closed when d_e' < 0.6 d_e, with d_e the neutral and d_e' the current lid distance.
// Throws facecap::Error (kBadInput) unless neutral_lid_distance_mm > 0 and the current
// distance is finite and >= 0.
EyeStatus ClassifyEye(double neutral_lid_distance_mm, double lid_distance_mm,
                      const EyeStatusOptions& options = {});

// The same from the two lid markers' positions (any common frame).
EyeStatus ClassifyEye(double neutral_lid_distance_mm, const Eigen::Vector3d& upper_lid,
                      const Eigen::Vector3d& lower_lid, const EyeStatusOptions& options = {});

}  // namespace facecap
