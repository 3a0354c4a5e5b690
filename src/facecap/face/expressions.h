#pragma once

// Named expressions as contraction sets (ContractionNames order) for the given rig: neutral,
// happiness, surprise, anger, sadness, fear, disgust, mouth_open, blink. Muscles are found by
// their names in the default rig (e.g. zygomatic_major_left); a rig that lacks one simply leaves
// it out.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "facecap/face/muscle_rig.h"

namespace facecap {

const std::vector<std::string>& ExpressionNames();

// Throws facecap::Error (kBadInput) naming the expression when it is unknown.
Eigen::VectorXd NamedExpression(const MuscleRig& rig, const std::string& name);

}  // namespace facecap
