#pragma once

// The tracker's results in facecap's output formats (DESIGN.md Contracts, issue 8 item 10):
// labelled trajectories (what markers.c3d / .trc are written from), markers.csv, head_pose.csv,
// eyes.csv and the tracking part of summary.json. All positions in the rig frame, mm.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>

#include "facecap/io/marker_trajectories.h"
#include "facecap/track/marker_template.h"
#include "facecap/track/tracker.h"

namespace facecap {

// One row per frame, one sample per template marker; a marker missing in a frame (or every
// marker of an unlabelled frame) is an invalid sample.
MarkerTrajectories ToMarkerTrajectories(const MarkerTemplate& layout,
                                        std::span<const TrackedFrame> frames, double rate_hz);

// markers.csv: frame,time_s,marker,x_mm,y_mm,z_mm,status (measured, recovered or filled); a
// missing marker has no row.
void WriteMarkersCsv(const std::filesystem::path& path, const MarkerTemplate& layout,
                     std::span<const TrackedFrame> frames);

// head_pose.csv: frame,time_s,rx,ry,rz,tx_mm,ty_mm,tz_mm,case (rig_from_face as a rotation
// vector in radians, as truth/head_pose.csv; case 0 for the initial stage, 1-3 the paper's
// cases); unlabelled and discarded frames have no row.
void WriteHeadPoseCsv(const std::filesystem::path& path, std::span<const TrackedFrame> frames);

// eyes.csv: frame,time_s,left_status,right_status,left_ratio,right_ratio (open, semi-open,
// closed; "unknown" and nan when an eye's lids are not both labelled), labelled frames only.
void WriteEyesCsv(const std::filesystem::path& path, std::span<const TrackedFrame> frames);

// {"frames", "initial_frame", "unlabelled_frames", "discarded_frames", "cases": {"1", "2", "3"},
//  "recoveries": {"eye", "mouth", "fitted_face"}, "samples": {"measured", "recovered", "missing"}}.
nlohmann::json TrackingSummaryToJson(const TrackingSummary& summary);

}  // namespace facecap
