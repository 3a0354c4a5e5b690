#include "facecap/pipeline/evaluation.h"

#include <Eigen/Geometry>
#include <cmath>
#include <iomanip>
#include <map>
#include <ostream>
#include <set>
#include <sstream>

#include "facecap/face/marker_layout.h"
#include "facecap/geometry/rotation.h"
#include "facecap/io/csv.h"
#include "facecap/util/error.h"

namespace facecap {

namespace fs = std::filesystem;

namespace {

struct ErrorStats {
  double sum_squares = 0;
  double max = 0;
  int64_t count = 0;
  void Add(double error) {
    sum_squares += error * error;
    max = std::max(max, error);
    ++count;
  }
  double Rms() const { return count == 0 ? 0.0 : std::sqrt(sum_squares / count); }
};

bool BothHave(const fs::path& result_dir, const fs::path& truth_dir, const char* name) {
  return fs::is_regular_file(result_dir / name) && fs::is_regular_file(truth_dir / name);
}

std::map<int64_t, size_t> RowsByFrame(const CsvTable& table) {
  std::map<int64_t, size_t> rows;
  const int frame = table.Column("frame");
  for (size_t r = 0; r < table.rows.size(); ++r) rows[table.Integer(r, frame)] = r;
  return rows;
}

// The result's samples labelled right (frame, marker), for the re-acquisition count.
using LabelledSamples = std::set<std::pair<int64_t, std::string>>;

nlohmann::ordered_json EvaluateMarkers(const CsvTable& result, const CsvTable& truth,
                                       const std::map<std::string, std::string>& group_of,
                                       const EvaluationOptions& options,
                                       nlohmann::ordered_json* labels,
                                       LabelledSamples* labelled_right) {
  // Truth per frame: every marker's position.
  std::map<int64_t, std::vector<std::pair<std::string, Eigen::Vector3d>>> truth_by_frame;
  std::map<std::pair<int64_t, std::string>, Eigen::Vector3d> truth_at;
  {
    const int f = truth.Column("frame"), m = truth.Column("marker");
    const int x = truth.Column("x_mm"), y = truth.Column("y_mm"), z = truth.Column("z_mm");
    for (size_t r = 0; r < truth.rows.size(); ++r) {
      const Eigen::Vector3d p(truth.Number(r, x), truth.Number(r, y), truth.Number(r, z));
      truth_by_frame[truth.Integer(r, f)].emplace_back(truth.Text(r, m), p);
      truth_at[{truth.Integer(r, f), truth.Text(r, m)}] = p;
    }
  }
  ErrorStats all;
  std::map<std::string, ErrorStats> groups;
  int64_t right = 0, swaps = 0, unknown = 0;
  std::map<std::string, int64_t> swapped_markers;
  const int f = result.Column("frame"), m = result.Column("marker");
  const int x = result.Column("x_mm"), y = result.Column("y_mm"), z = result.Column("z_mm");
  for (size_t r = 0; r < result.rows.size(); ++r) {
    const int64_t frame = result.Integer(r, f);
    const std::string& name = result.Text(r, m);
    const auto it = truth_at.find({frame, name});
    if (it == truth_at.end()) {
      ++unknown;
      continue;
    }
    const Eigen::Vector3d p(result.Number(r, x), result.Number(r, y), result.Number(r, z));
    const double error = (p - it->second).norm();
    all.Add(error);
    const auto group = group_of.find(name);
    if (group != group_of.end()) groups[group->second].Add(error);
    if (error <= options.label_tolerance_mm) {
      ++right;
      labelled_right->insert(it->first);
      continue;
    }
    for (const auto& [other, q] : truth_by_frame[frame]) {
      if (other != name && (p - q).norm() <= options.label_tolerance_mm) {
        ++swaps;
        ++swapped_markers[name];
        break;
      }
    }
  }
  nlohmann::ordered_json markers;
  markers["samples"] = all.count;
  markers["rms_mm"] = all.Rms();
  markers["max_mm"] = all.max;
  markers["samples_without_truth"] = unknown;
  nlohmann::ordered_json by_group = nlohmann::ordered_json::object();
  for (const auto& [name, stats] : groups) {
    by_group[name] = {{"samples", stats.count}, {"rms_mm", stats.Rms()}, {"max_mm", stats.max}};
  }
  markers["groups"] = by_group;
  (*labels)["tolerance_mm"] = options.label_tolerance_mm;
  (*labels)["samples"] = all.count;
  (*labels)["accuracy"] = all.count == 0 ? 0.0 : static_cast<double>(right) / all.count;
  (*labels)["identity_swaps"] = swaps;
  (*labels)["swapped_markers"] = swapped_markers;
  return markers;
}

nlohmann::ordered_json EvaluatePose(const CsvTable& result, const CsvTable& truth) {
  const std::map<int64_t, size_t> truth_rows = RowsByFrame(truth);
  const auto read = [](const CsvTable& table, size_t r, Eigen::Vector3d* rotation,
                       Eigen::Vector3d* translation) {
    *rotation = {table.Number(r, table.Column("rx")), table.Number(r, table.Column("ry")),
                 table.Number(r, table.Column("rz"))};
    *translation = {table.Number(r, table.Column("tx_mm")), table.Number(r, table.Column("ty_mm")),
                    table.Number(r, table.Column("tz_mm"))};
  };
  ErrorStats rotation_deg, translation_mm;
  const int f = result.Column("frame");
  for (size_t r = 0; r < result.rows.size(); ++r) {
    const auto it = truth_rows.find(result.Integer(r, f));
    if (it == truth_rows.end()) continue;
    Eigen::Vector3d result_r, result_t, truth_r, truth_t;
    read(result, r, &result_r, &result_t);
    read(truth, it->second, &truth_r, &truth_t);
    const Eigen::Matrix3d difference =
        RotationVectorToMatrix(result_r).transpose() * RotationVectorToMatrix(truth_r);
    rotation_deg.Add(Eigen::AngleAxisd(difference).angle() * 180.0 / M_PI);
    translation_mm.Add((result_t - truth_t).norm());
  }
  return {{"frames", rotation_deg.count},
          {"rotation_rms_deg", rotation_deg.Rms()},
          {"rotation_max_deg", rotation_deg.max},
          {"translation_rms_mm", translation_mm.Rms()},
          {"translation_max_mm", translation_mm.max}};
}

nlohmann::ordered_json EvaluateMuscles(const CsvTable& result, const CsvTable& truth) {
  const std::map<int64_t, size_t> truth_rows = RowsByFrame(truth);
  std::vector<std::string> names;
  for (const std::string& column : truth.header) {
    if (column != "frame" && column != "time_s" && result.HasColumn(column)) {
      names.push_back(column);
    }
  }
  std::map<std::string, ErrorStats> per;
  ErrorStats muscles;
  const int f = result.Column("frame");
  for (size_t r = 0; r < result.rows.size(); ++r) {
    const auto it = truth_rows.find(result.Integer(r, f));
    if (it == truth_rows.end()) continue;
    for (const std::string& name : names) {
      const double value = result.Number(r, result.Column(name));
      const double expected = truth.Number(it->second, truth.Column(name));
      if (!std::isfinite(value) || !std::isfinite(expected)) continue;
      per[name].Add(std::abs(value - expected));
      if (name != "mouth_open" && name.rfind("eyelid_", 0) != 0) {
        muscles.Add(std::abs(value - expected));
      }
    }
  }
  nlohmann::ordered_json out;
  out["frames"] = per.empty() ? 0 : per.begin()->second.count;
  out["rms"] = muscles.Rms();
  out["max"] = muscles.max;
  out["mouth_open_rms"] = per.count("mouth_open") ? per["mouth_open"].Rms() : 0.0;
  nlohmann::ordered_json per_json = nlohmann::ordered_json::object();
  for (const std::string& name : names) {
    if (per.count(name)) per_json[name] = per[name].Rms();
  }
  out["per_contraction_rms"] = per_json;
  return out;
}

nlohmann::ordered_json EvaluateEyes(const CsvTable& result, const CsvTable& truth) {
  const std::map<int64_t, size_t> truth_rows = RowsByFrame(truth);
  int64_t eye_frames = 0, agree = 0, unknown = 0;
  const int f = result.Column("frame");
  for (size_t r = 0; r < result.rows.size(); ++r) {
    const auto it = truth_rows.find(result.Integer(r, f));
    if (it == truth_rows.end()) continue;
    for (const char* column : {"left_status", "right_status"}) {
      ++eye_frames;
      const std::string& status = result.Text(r, result.Column(column));
      if (status == "unknown") ++unknown;
      if (status == truth.Text(it->second, truth.Column(column))) ++agree;
    }
  }
  // Unknown (a lid seen by fewer than two cameras) is reported, not guessed; a known status
  // that disagrees is the error a user would not see.
  const int64_t known = eye_frames - unknown;
  return {{"eye_frames", eye_frames},
          {"agreement_percent", eye_frames == 0 ? 0.0 : 100.0 * agree / eye_frames},
          {"unknown_eye_frames", unknown},
          {"agreement_where_known_percent", known == 0 ? 0.0 : 100.0 * agree / known}};
}

// Re-acquisition (issue 8): a marker comes back into view when it is seen by two or more
// cameras (truth/visibility.csv) after at least one frame seen by fewer, having been seen by two
// before. It is re-acquired within the window when the result labels it right (within the label
// tolerance of its truth) in one of the window's first frames of that return; a return seen for
// fewer frames than the window has only those. A frame the result discarded labels nothing.
nlohmann::ordered_json EvaluateReacquisition(const CsvTable& result,
                                             const LabelledSamples& labelled_right,
                                             const CsvTable& visibility,
                                             const EvaluationOptions& options) {
  int64_t last_result_frame = -1;
  const int result_frame = result.Column("frame");
  for (size_t r = 0; r < result.rows.size(); ++r) {
    last_result_frame = std::max(last_result_frame, result.Integer(r, result_frame));
  }
  // Views per marker and frame, over the frames the result covers.
  std::map<std::string, std::map<int64_t, int>> views;
  {
    const int f = visibility.Column("frame"), m = visibility.Column("marker");
    const int visible = visibility.Column("visible");
    for (size_t r = 0; r < visibility.rows.size(); ++r) {
      const int64_t frame = visibility.Integer(r, f);
      if (frame > last_result_frame) continue;
      int& count = views[visibility.Text(r, m)][frame];
      count += visibility.Integer(r, visible) != 0 ? 1 : 0;
    }
  }
  const int window = options.reacquisition_window_frames;
  int64_t returns = 0, within = 0, later = 0, not_while_seen = 0, max_delay = 0;
  std::map<std::string, int64_t> missed_markers;
  for (const auto& [name, by_frame] : views) {
    bool seen_before = false, away = false;
    for (auto it = by_frame.begin(); it != by_frame.end(); ++it) {
      const bool seen = it->second >= 2;
      if (seen && away) {
        ++returns;
        // The first frame of this return, while it lasts, that labels the marker right.
        int64_t delay = -1;
        for (auto run = it; run != by_frame.end() && run->second >= 2; ++run) {
          if (labelled_right.count({run->first, name}) != 0) {
            delay = run->first - it->first;
            break;
          }
        }
        if (delay >= 0 && delay < window) {
          ++within;
          max_delay = std::max(max_delay, delay);
        } else {
          ++(delay >= 0 ? later : not_while_seen);
          ++missed_markers[name];
        }
      }
      away = !seen && (seen_before || away);
      seen_before = seen_before || seen;
    }
  }
  return {{"window_frames", window},
          {"returns", returns},
          {"within_window", within},
          {"fraction", returns == 0 ? 1.0 : static_cast<double>(within) / returns},
          {"max_delay_frames_within", max_delay},
          {"later", later},
          {"not_while_seen", not_while_seen},
          {"missed_markers", missed_markers}};
}

}  // namespace

void EvaluationOptions::Check() const {
  if (!(label_tolerance_mm > 0) || !std::isfinite(label_tolerance_mm)) {
    throw BadInput("evaluation options: label_tolerance_mm", "must be finite and > 0");
  }
  if (reacquisition_window_frames < 1) {
    throw BadInput("evaluation options: reacquisition_window_frames", "must be at least 1");
  }
}

nlohmann::ordered_json EvaluateResult(const fs::path& result_dir, const fs::path& truth_dir,
                                      const fs::path& layout_path,
                                      const EvaluationOptions& options) {
  options.Check();
  for (const fs::path& dir : {result_dir, truth_dir}) {
    if (!fs::is_directory(dir)) throw BadInput(dir.string(), "is not a folder");
  }
  std::map<std::string, std::string> group_of;
  if (!layout_path.empty() && fs::is_regular_file(layout_path)) {
    for (const Marker& marker : ReadLayout(layout_path).markers) {
      group_of[marker.name] = marker.group;
    }
  }
  nlohmann::ordered_json out;
  out["result"] = result_dir.string();
  out["truth"] = truth_dir.string();
  if (BothHave(result_dir, truth_dir, "markers.csv")) {
    const CsvTable result_markers = ReadCsv(result_dir / "markers.csv");
    nlohmann::ordered_json labels;
    LabelledSamples labelled_right;
    out["markers"] = EvaluateMarkers(result_markers, ReadCsv(truth_dir / "markers.csv"), group_of,
                                     options, &labels, &labelled_right);
    out["labels"] = labels;
    if (fs::is_regular_file(truth_dir / "visibility.csv")) {
      out["reacquisition"] = EvaluateReacquisition(result_markers, labelled_right,
                                                   ReadCsv(truth_dir / "visibility.csv"), options);
    }
  }
  if (BothHave(result_dir, truth_dir, "head_pose.csv")) {
    out["pose"] =
        EvaluatePose(ReadCsv(result_dir / "head_pose.csv"), ReadCsv(truth_dir / "head_pose.csv"));
  }
  if (BothHave(result_dir, truth_dir, "muscles.csv")) {
    out["muscles"] =
        EvaluateMuscles(ReadCsv(result_dir / "muscles.csv"), ReadCsv(truth_dir / "muscles.csv"));
  }
  if (BothHave(result_dir, truth_dir, "eyes.csv")) {
    out["eyes"] = EvaluateEyes(ReadCsv(result_dir / "eyes.csv"), ReadCsv(truth_dir / "eyes.csv"));
  }
  if (out.size() == 2) {
    throw BadInput(result_dir.string() + " and " + truth_dir.string(),
                   "share none of markers.csv, head_pose.csv, muscles.csv, eyes.csv",
                   "give a result folder of facecap track or solve and a take's truth/ folder");
  }
  return out;
}

void PrintEvaluation(const nlohmann::ordered_json& evaluation, std::ostream& out) {
  const auto row = [&](const std::string& name, const std::string& value) {
    out << "  " << std::left << std::setw(34) << name << value << "\n";
  };
  const auto number = [](const nlohmann::ordered_json& value, int precision) {
    std::ostringstream text;
    text << std::fixed << std::setprecision(precision) << value.get<double>();
    return text.str();
  };
  if (evaluation.contains("markers")) {
    const auto& markers = evaluation["markers"];
    out << "markers (mm)\n";
    row("samples", std::to_string(markers["samples"].get<int64_t>()));
    row("RMS / max", number(markers["rms_mm"], 3) + " / " + number(markers["max_mm"], 3));
    for (const auto& [group, stats] : markers["groups"].items()) {
      row("  " + group, number(stats["rms_mm"], 3) + " / " + number(stats["max_mm"], 3));
    }
    const auto& labels = evaluation["labels"];
    out << "labels\n";
    row("accuracy (within " + number(labels["tolerance_mm"], 1) + " mm)",
        number(100.0 * labels["accuracy"].get<double>(), 2) + " %");
    row("identity swaps", std::to_string(labels["identity_swaps"].get<int64_t>()));
  }
  if (evaluation.contains("reacquisition")) {
    const auto& back = evaluation["reacquisition"];
    out << "re-acquisition (back in two or more views)\n";
    row("within " + std::to_string(back["window_frames"].get<int>()) + " frames",
        std::to_string(back["within_window"].get<int64_t>()) + " of " +
            std::to_string(back["returns"].get<int64_t>()) + " (" +
            number(100.0 * back["fraction"].get<double>(), 2) + " %)");
    row("  later / not while seen", std::to_string(back["later"].get<int64_t>()) + " / " +
                                        std::to_string(back["not_while_seen"].get<int64_t>()));
  }
  if (evaluation.contains("pose")) {
    const auto& pose = evaluation["pose"];
    out << "head pose\n";
    row("frames", std::to_string(pose["frames"].get<int64_t>()));
    row("rotation RMS / max (deg)",
        number(pose["rotation_rms_deg"], 4) + " / " + number(pose["rotation_max_deg"], 4));
    row("translation RMS / max (mm)",
        number(pose["translation_rms_mm"], 4) + " / " + number(pose["translation_max_mm"], 4));
  }
  if (evaluation.contains("muscles")) {
    const auto& muscles = evaluation["muscles"];
    out << "muscles (contraction)\n";
    row("RMS over muscles / max", number(muscles["rms"], 4) + " / " + number(muscles["max"], 4));
    row("mouth opening RMS", number(muscles["mouth_open_rms"], 4));
    for (const auto& [name, rms] : muscles["per_contraction_rms"].items()) {
      row("  " + name, number(rms, 4));
    }
  }
  if (evaluation.contains("eyes")) {
    const auto& eyes = evaluation["eyes"];
    out << "eyes\n";
    row("status agreement", number(eyes["agreement_percent"], 2) + " % of " +
                                std::to_string(eyes["eye_frames"].get<int64_t>()) + " eye-frames");
    row("  where known", number(eyes["agreement_where_known_percent"], 2) + " % (" +
                             std::to_string(eyes["unknown_eye_frames"].get<int64_t>()) +
                             " unknown)");
  }
}

}  // namespace facecap
