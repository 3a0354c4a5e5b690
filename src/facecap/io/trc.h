#pragma once

// TRC: OpenSim's tab-separated marker trajectory format ("PathFileType 4 (X/Y/Z)"), read by
// OpenSim, Mokka and most biomechanics tools. Positions in mm; a missing marker leaves its three
// fields empty.

#include <filesystem>

#include "facecap/io/marker_trajectories.h"

namespace facecap {

void WriteTrc(const MarkerTrajectories& trajectories, const std::filesystem::path& path);

}  // namespace facecap
