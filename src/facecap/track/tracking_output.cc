#include "facecap/track/tracking_output.h"

#include <limits>
#include <string>

#include "facecap/io/csv.h"

namespace facecap {
namespace {

MarkerStatus ToMarkerStatus(TrackedMarkerState state) {
  switch (state) {
    case TrackedMarkerState::kRecovered:
      return MarkerStatus::kRecovered;
    case TrackedMarkerState::kFilled:
      return MarkerStatus::kFilled;
    default:
      return MarkerStatus::kMeasured;
  }
}

}  // namespace

MarkerTrajectories ToMarkerTrajectories(const MarkerTemplate& layout,
                                        std::span<const TrackedFrame> frames, double rate_hz) {
  MarkerTrajectories trajectories;
  trajectories.rate_hz = rate_hz;
  for (const TemplateMarker& marker : layout.markers) trajectories.labels.push_back(marker.name);
  trajectories.samples.reserve(frames.size());
  for (const TrackedFrame& frame : frames) {
    std::vector<MarkerSample> row(layout.size());
    for (int m = 0; m < layout.size() && frame.labelled; ++m) {
      const TrackedMarker& marker = frame.markers[m];
      if (!marker.valid()) continue;
      row[m].valid = true;
      row[m].position_mm = marker.position_in_rig;
      row[m].status = ToMarkerStatus(marker.state);
    }
    trajectories.samples.push_back(std::move(row));
  }
  return trajectories;
}

void WriteMarkersCsv(const std::filesystem::path& path, const MarkerTemplate& layout,
                     std::span<const TrackedFrame> frames) {
  CsvWriter writer(path, {"frame", "time_s", "marker", "x_mm", "y_mm", "z_mm", "status"});
  for (const TrackedFrame& frame : frames) {
    if (!frame.labelled) continue;
    for (int m = 0; m < layout.size(); ++m) {
      const TrackedMarker& marker = frame.markers[m];
      if (!marker.valid()) continue;
      writer.AddRow({frame.frame, frame.time_s, layout.markers[m].name, marker.position_in_rig.x(),
                     marker.position_in_rig.y(), marker.position_in_rig.z(),
                     TrackedMarkerStateName(marker.state)});
    }
  }
  writer.Close();
}

void WriteHeadPoseCsv(const std::filesystem::path& path, std::span<const TrackedFrame> frames) {
  CsvWriter writer(path, {"frame", "time_s", "rx", "ry", "rz", "tx_mm", "ty_mm", "tz_mm", "case"});
  for (const TrackedFrame& frame : frames) {
    if (!frame.labelled) continue;
    const Eigen::Vector3d rotation = frame.rig_from_face.RotationVector();
    const Eigen::Vector3d& translation = frame.rig_from_face.translation;
    writer.AddRow({frame.frame, frame.time_s, rotation.x(), rotation.y(), rotation.z(),
                   translation.x(), translation.y(), translation.z(),
                   static_cast<int>(frame.tracking_case)});
  }
  writer.Close();
}

void WriteEyesCsv(const std::filesystem::path& path, std::span<const TrackedFrame> frames) {
  CsvWriter writer(path,
                   {"frame", "time_s", "left_status", "right_status", "left_ratio", "right_ratio"});
  const auto status = [](const std::optional<EyeStatus>& eye) {
    return eye ? EyeStateName(eye->state) : std::string_view("unknown");
  };
  const auto ratio = [](const std::optional<EyeStatus>& eye) {
    return eye ? eye->ratio : std::numeric_limits<double>::quiet_NaN();
  };
  for (const TrackedFrame& frame : frames) {
    if (!frame.labelled) continue;
    writer.AddRow({frame.frame, frame.time_s, status(frame.eyes[0]), status(frame.eyes[1]),
                   ratio(frame.eyes[0]), ratio(frame.eyes[1])});
  }
  writer.Close();
}

nlohmann::json TrackingSummaryToJson(const TrackingSummary& summary) {
  nlohmann::json cases = nlohmann::json::object();
  for (const auto& [key, count] : summary.cases) cases[std::to_string(key)] = count;
  nlohmann::json recoveries = nlohmann::json::object();
  for (const auto& [key, count] : summary.recoveries) recoveries[key] = count;
  return {{"frames", summary.frames},
          {"initial_frame", summary.initial_frame},
          {"unlabelled_frames", summary.unlabelled_frames},
          {"discarded_frames", summary.discarded_frames},
          {"cases", cases},
          {"recoveries", recoveries},
          {"samples",
           {{"measured", summary.measured_samples},
            {"recovered", summary.recovered_samples},
            {"missing", summary.missing_samples}}}};
}

}  // namespace facecap
