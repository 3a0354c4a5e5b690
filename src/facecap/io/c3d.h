#pragma once

// C3D (c3d.org, "The C3D File Format User Guide"): the binary motion-capture format that
// biomechanics and animation tools (Vicon Nexus, Mokka, Blender add-ons, OpenSim) read.
//
// facecap writes: a 512-byte header block, a parameter section with the POINT (USED, SCALE,
// RATE, DATA_START, FRAMES, UNITS, LABELS, DESCRIPTIONS), ANALOG (USED, RATE), TRIAL
// (ACTUAL_START_FIELD, ACTUAL_END_FIELD) and MANUFACTURER groups, and floating-point 3-D data
// (POINT:SCALE < 0) with Intel byte order. A missing marker has residual -1, a gap-filled one
// residual 0 (the specification's meaning of 0), a measured or recovered one its residual in mm
// (at least one step of |POINT:SCALE|). Reading gives residual 0 back as kFilled.
//
// facecap reads: Intel, DEC and MIPS byte orders, floating-point and scaled-integer data, analog
// samples skipped, LABELS continued in LABELS2.., units mm, cm or m converted to mm.

#include <filesystem>

#include "facecap/io/marker_trajectories.h"

namespace facecap {

// Throws facecap::Error (kBadInput) for trajectories that C3D cannot hold (more than 255 markers,
// labels longer than 255 characters); writes atomically.
void WriteC3d(const MarkerTrajectories& trajectories, const std::filesystem::path& path);

// Throws facecap::Error (kBadInput) naming the file and what is wrong for a file that is not C3D
// or is truncated.
MarkerTrajectories ReadC3d(const std::filesystem::path& path);

}  // namespace facecap
