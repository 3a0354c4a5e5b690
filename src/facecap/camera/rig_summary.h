#pragma once

#include <ostream>
#include <string>

#include "facecap/camera/rig.h"

namespace facecap {

// Prints a rig for a person: one line per camera (size, focal lengths, principal point,
// distortion), then the baseline in mm and the angle between optical axes of every pair.
void PrintRigSummary(const Rig& rig, const std::string& source, std::ostream& out);

}  // namespace facecap
