#include "facecap/pipeline/marker_solve.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <optional>

#include "facecap/face/eye_status.h"
#include "facecap/face/marker_layout.h"
#include "facecap/geometry/horn_alignment.h"
#include "facecap/io/c3d.h"
#include "facecap/io/csv.h"
#include "facecap/io/report_page.h"
#include "facecap/pipeline/expression_solver.h"
#include "facecap/pipeline/output_folder.h"
#include "facecap/pipeline/result_files.h"
#include "facecap/track/face_template.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {

namespace fs = std::filesystem;

namespace {

MarkerTrajectories ReadMarkersCsv(const fs::path& path, double fallback_fps) {
  const CsvTable table = ReadCsv(path);
  const int frame_column = table.Column("frame"), time_column = table.Column("time_s");
  const int marker_column = table.Column("marker");
  const int x = table.Column("x_mm"), y = table.Column("y_mm"), z = table.Column("z_mm");
  const int status_column = table.HasColumn("status") ? table.Column("status") : -1;
  MarkerTrajectories trajectories;
  std::map<std::string, int> index_of;
  std::map<int64_t, double> time_of;
  int64_t first = 0, last = -1;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const int64_t frame = table.Integer(r, frame_column);
    if (frame < 0) {
      throw BadInput(path.string() + ": line " + std::to_string(r + 2), "frame must be >= 0");
    }
    if (last < first) first = last = frame;
    first = std::min(first, frame);
    last = std::max(last, frame);
    time_of[frame] = table.Number(r, time_column);
    const std::string& name = table.Text(r, marker_column);
    if (index_of.emplace(name, static_cast<int>(trajectories.labels.size())).second) {
      trajectories.labels.push_back(name);
    }
  }
  if (table.rows.empty()) throw BadInput(path.string(), "has no marker rows");
  trajectories.samples.assign(last + 1, std::vector<MarkerSample>(trajectories.labels.size()));
  for (size_t r = 0; r < table.rows.size(); ++r) {
    MarkerSample& sample =
        trajectories
            .samples[table.Integer(r, frame_column)][index_of[table.Text(r, marker_column)]];
    sample.position_mm = {table.Number(r, x), table.Number(r, y), table.Number(r, z)};
    sample.valid = sample.position_mm.allFinite();
    if (status_column >= 0) {
      const std::string& status = table.Text(r, status_column);
      sample.status = status == "recovered" ? MarkerStatus::kRecovered
                      : status == "filled"  ? MarkerStatus::kFilled
                                            : MarkerStatus::kMeasured;
    }
  }
  trajectories.rate_hz = fallback_fps;
  if (time_of.size() >= 2) {
    const auto a = time_of.begin(), b = std::prev(time_of.end());
    if (b->second > a->second)
      trajectories.rate_hz = (b->first - a->first) / (b->second - a->second);
  }
  trajectories.Check(path.string());
  return trajectories;
}

void WriteSolvedEyesCsv(const fs::path& path, const std::vector<SolvedFrame>& frames,
                        const std::vector<std::array<std::optional<EyeStatus>, 2>>& eyes) {
  CsvWriter writer(path,
                   {"frame", "time_s", "left_status", "right_status", "left_ratio", "right_ratio"});
  const auto status = [](const std::optional<EyeStatus>& eye) -> std::string {
    return eye ? std::string(EyeStateName(eye->state)) : "unknown";
  };
  const auto ratio = [](const std::optional<EyeStatus>& eye) {
    return eye ? eye->ratio : std::numeric_limits<double>::quiet_NaN();
  };
  for (size_t f = 0; f < frames.size(); ++f) {
    if (!frames[f].has_pose) continue;
    writer.AddRow({frames[f].frame, frames[f].time_s, status(eyes[f][0]), status(eyes[f][1]),
                   ratio(eyes[f][0]), ratio(eyes[f][1])});
  }
  writer.Close();
}

}  // namespace

void SolveMarkersOptions::Check() const {
  solver.Check();
  if (!(fps > 0) || !std::isfinite(fps)) throw BadInput("--fps", "must be > 0");
}

MarkerTrajectories ReadLabelledMarkers(const fs::path& path, double fallback_fps) {
  if (!fs::is_regular_file(path)) {
    throw BadInput(path.string(), "no such file", "give markers.csv or a .c3d file");
  }
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
  if (extension == ".c3d") return ReadC3d(path);
  return ReadMarkersCsv(path, fallback_fps);
}

nlohmann::ordered_json SolveMarkers(const fs::path& markers_path, const fs::path& out,
                                    const FaceModel& model, const SolveMarkersOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const MarkerTrajectories trajectories = ReadLabelledMarkers(markers_path, options.fps);
  const MarkerTemplate layout = MarkerTemplateFromFaceModel(model);

  // Labels to layout markers; every label must be known.
  std::vector<int> layout_of_label(trajectories.labels.size(), -1);
  std::vector<std::string> unknown;
  for (size_t l = 0; l < trajectories.labels.size(); ++l) {
    layout_of_label[l] = layout.IndexOf(trajectories.labels[l]);
    if (layout_of_label[l] < 0) unknown.push_back(trajectories.labels[l]);
  }
  if (!unknown.empty()) {
    std::string names;
    for (size_t i = 0; i < unknown.size() && i < 12; ++i) names += (i ? ", " : "") + unknown[i];
    if (unknown.size() > 12) names += ", ... (" + std::to_string(unknown.size()) + " in all)";
    throw BadInput(markers_path.string(), "labels match no marker of the face layout: " + names,
                   "rename them to the layout's names (facecap's layout.yaml) or give --face "
                   "with a rig whose markers carry these names");
  }
  std::vector<int> label_of_layout(layout.size(), -1);
  for (size_t l = 0; l < layout_of_label.size(); ++l) label_of_layout[layout_of_label[l]] = l;
  const std::vector<int> rigid = layout.RigidIndices();
  const int rigid_found = static_cast<int>(
      std::count_if(rigid.begin(), rigid.end(), [&](int m) { return label_of_layout[m] >= 0; }));
  if (rigid_found < 3) {
    throw BadInput(markers_path.string(),
                   "has " + std::to_string(rigid_found) +
                       " of the layout's rigid markers; the head pose needs at least 3",
                   "label at least three markers of the layout's rigid group");
  }

  OutputFolder folder(out);
  const ExpressionSolver solver(model, options.solver);
  const std::optional<EyeMarkers> eye_markers[2] = {layout.Eye(Side::kLeft),
                                                    layout.Eye(Side::kRight)};
  std::vector<SolvedFrame> frames;
  std::vector<std::array<std::optional<EyeStatus>, 2>> eyes;
  std::optional<ExpressionFrame> previous;  // The last solved frame's.
  int posed = 0, solved = 0;
  for (int f = 0; f < trajectories.frame_count(); ++f) {
    const std::vector<MarkerSample>& samples = trajectories.samples[f];
    SolvedFrame& frame = frames.emplace_back();
    frame.frame = f;
    frame.time_s = f / trajectories.rate_hz;
    eyes.emplace_back();
    const auto sample_of = [&](int m) -> const MarkerSample* {
      const int l = label_of_layout[m];
      return l >= 0 && samples[l].valid ? &samples[l] : nullptr;
    };
    std::vector<Eigen::Vector3d> in_face, in_rig;
    for (int m : rigid) {
      if (const MarkerSample* sample = sample_of(m)) {
        in_face.push_back(layout.markers[m].neutral_in_face);
        in_rig.push_back(sample->position_mm);
      }
    }
    const HornAlignment alignment = AlignHorn(in_face, in_rig);
    if (!alignment.ok()) continue;
    frame.has_pose = true;
    frame.rig_from_face = alignment.q_from_p;
    ++posed;
    const Rigid3 face_from_rig = frame.rig_from_face.Inverse();
    std::vector<Eigen::Vector3d> displacements(layout.size(), Eigen::Vector3d::Zero());
    const std::unique_ptr<bool[]> seen(new bool[layout.size()]);
    std::vector<Eigen::Vector3d> in_face_now(layout.size());
    for (int m = 0; m < layout.size(); ++m) {
      const MarkerSample* sample = sample_of(m);
      seen[m] = sample != nullptr;
      if (!seen[m]) continue;
      in_face_now[m] = face_from_rig * sample->position_mm;
      displacements[m] = in_face_now[m] - layout.markers[m].neutral_in_face;
    }
    std::array<std::optional<double>, 2> ratios;
    for (int eye = 0; eye < 2; ++eye) {
      if (!eye_markers[eye]) continue;
      const int upper = eye_markers[eye]->upper_lid, lower = eye_markers[eye]->lower_lid;
      if (!seen[upper] || !seen[lower]) continue;
      eyes.back()[eye] = ClassifyEye(layout.NeutralLidDistance(*eye_markers[eye]),
                                     in_face_now[upper], in_face_now[lower]);
      ratios[eye] = eyes.back()[eye]->ratio;
    }
    const ExpressionFrame expression =
        solver.Solve(displacements, std::span<const bool>(seen.get(), layout.size()), ratios,
                     previous ? &*previous : nullptr);
    frame.has_expression = expression.solve.ok();
    frame.contractions = expression.contractions;
    frame.fit_residual_mm = expression.solve.residual_rms_mm;
    if (frame.has_expression) {
      ++solved;
      previous = expression;
    }
  }

  WriteLayout(model.layout, folder / "layout.yaml");
  WritePoseCsv(folder / "head_pose.csv", frames);
  WriteMusclesCsv(folder / "muscles.csv", solver.contraction_names(), frames);
  WriteSolvedEyesCsv(folder / "eyes.csv", frames, eyes);
  WriteFaceGlb(model, frames, trajectories.rate_hz, folder / "face.glb");
  nlohmann::ordered_json summary;
  summary["markers_file"] = markers_path.string();
  summary["frames"] = trajectories.frame_count();
  summary["labels"] = trajectories.labels.size();
  summary["rigid_markers"] = rigid_found;
  summary["posed_frames"] = posed;
  summary["solved_frames"] = solved;
  summary["fps"] = trajectories.rate_hz;
  summary["time_s"] = {
      {"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  WriteFileAtomically(folder / "summary.json",
                      [&](std::ostream& stream) { stream << summary.dump(2) << "\n"; });
  ReportPageInput report;
  report.title = "facecap solve: " + markers_path.filename().string();
  report.result_dir = folder.staging();
  WriteReportPage(report);
  folder.Commit();
  return summary;
}

}  // namespace facecap
