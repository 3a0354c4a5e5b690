#include "facecap/pipeline/result_files.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <set>

#include "facecap/face/deformation.h"
#include "facecap/face/muscle_rig.h"
#include "facecap/io/animated_glb.h"
#include "facecap/io/csv.h"

namespace facecap {

namespace fs = std::filesystem;

void WriteMusclesCsv(const fs::path& path, const std::vector<std::string>& names,
                     const std::vector<SolvedFrame>& frames) {
  std::vector<std::string> header = {"frame", "time_s"};
  header.insert(header.end(), names.begin(), names.end());
  header.push_back("fit_residual_mm");
  CsvWriter writer(path, header);
  std::vector<CsvField> row;
  for (const SolvedFrame& frame : frames) {
    if (!frame.has_expression) continue;
    row.clear();
    row.emplace_back(frame.frame);
    row.emplace_back(frame.time_s);
    for (int j = 0; j < frame.contractions.size(); ++j) row.emplace_back(frame.contractions[j]);
    row.emplace_back(frame.fit_residual_mm);
    writer.AddRow(row);
  }
  writer.Close();
}

void WritePoseCsv(const fs::path& path, const std::vector<SolvedFrame>& frames) {
  CsvWriter writer(path, {"frame", "time_s", "rx", "ry", "rz", "tx_mm", "ty_mm", "tz_mm"});
  for (const SolvedFrame& frame : frames) {
    if (!frame.has_pose) continue;
    const Eigen::Vector3d r = frame.rig_from_face.RotationVector();
    const Eigen::Vector3d& t = frame.rig_from_face.translation;
    writer.AddRow({frame.frame, frame.time_s, r.x(), r.y(), r.z(), t.x(), t.y(), t.z()});
  }
  writer.Close();
}

void WriteFaceGlb(const FaceModel& model, const std::vector<SolvedFrame>& frames,
                  double frame_rate_hz, const fs::path& path) {
  const FaceDeformer deformer(model);
  const int entries = ContractionCount(model.muscles);
  const std::vector<std::string> names = ContractionNames(model.muscles);
  AnimatedMesh mesh;
  mesh.positions_mm = model.neutral_mesh.vertices;
  mesh.normals = VertexNormals(model.neutral_mesh, model.neutral_mesh.vertices);
  mesh.triangles = model.neutral_mesh.triangles;
  mesh.frame_rate_hz = frame_rate_hz;
  for (int j = 0; j < entries; ++j) {
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(entries);
    unit[j] = 1.0;
    const std::vector<Eigen::Vector3d> moved = deformer.DeformVertices(unit, DeformMode::kLinear);
    MorphTarget& target = mesh.targets.emplace_back();
    target.name = names[j];
    target.position_deltas_mm.resize(moved.size());
    for (size_t v = 0; v < moved.size(); ++v) {
      target.position_deltas_mm[v] = moved[v] - model.neutral_mesh.vertices[v];
    }
  }
  std::vector<double> weights(entries, 0.0);
  std::optional<Rigid3> pose;
  for (const SolvedFrame& frame : frames) {
    if (frame.has_pose) pose = frame.rig_from_face;
    if (frame.has_expression) {
      for (int j = 0; j < entries; ++j) {
        if (std::isfinite(frame.contractions[j])) weights[j] = frame.contractions[j];
      }
    }
    mesh.weights.push_back(weights);
    mesh.rig_from_face.push_back(pose.value_or(Rigid3()));
  }
  // Frames before the first pose take the first one, so the face does not jump from the origin.
  const auto first =
      std::find_if(frames.begin(), frames.end(), [](const SolvedFrame& f) { return f.has_pose; });
  if (first != frames.end()) {
    for (size_t i = 0; !frames[i].has_pose; ++i) mesh.rig_from_face[i] = first->rig_from_face;
  }
  mesh.Check(path.string());
  WriteAnimatedGlb(mesh, path);
}

std::vector<ReportStill> KeyEventStills(const std::vector<std::string>& names,
                                        const std::vector<SolvedFrame>& frames,
                                        const fs::path& truth_dir, int limit) {
  std::vector<ReportStill> stills;
  std::set<int> taken;
  const auto add = [&](int frame, const std::string& caption) {
    if (frame < 0 || static_cast<int>(stills.size()) >= limit || !taken.insert(frame).second) {
      return;
    }
    stills.push_back({frame, caption});
  };
  const auto index_of = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  };
  const int mouth = index_of("mouth_open");
  const std::array<int, 2> lids = {index_of("eyelid_left"), index_of("eyelid_right")};
  // Peak of any muscle, widest mouth, deepest blink.
  int peak_frame = -1, mouth_frame = -1, blink_frame = -1;
  double peak = 0.2, mouth_peak = 0.2, blink_peak = 0.5;
  std::string peak_name;
  for (const SolvedFrame& frame : frames) {
    if (!frame.has_expression) continue;
    for (int j = 0; j < frame.contractions.size(); ++j) {
      const double c = frame.contractions[j];
      if (!std::isfinite(c)) continue;
      if (j == mouth) {
        if (c > mouth_peak) mouth_peak = c, mouth_frame = frame.frame;
      } else if (j == lids[0] || j == lids[1]) {
        if (c > blink_peak) blink_peak = c, blink_frame = frame.frame;
      } else if (c > peak) {
        peak = c, peak_frame = frame.frame, peak_name = names[j];
      }
    }
  }
  // Fastest head turn between consecutive posed frames.
  int turn_frame = -1;
  double turn_rate = 0;
  for (size_t i = 1; i < frames.size(); ++i) {
    if (!frames[i].has_pose || !frames[i - 1].has_pose) continue;
    const double dt = frames[i].time_s - frames[i - 1].time_s;
    if (dt <= 0) continue;
    const Rigid3 step = frames[i].rig_from_face * frames[i - 1].rig_from_face.Inverse();
    const double rate = step.RotationVector().norm() / dt;
    if (rate > turn_rate) turn_rate = rate, turn_frame = frames[i].frame;
  }
  add(peak_frame, "peak contraction: " + peak_name);
  add(mouth_frame, "widest mouth opening");
  add(blink_frame, "deepest blink");
  if (turn_frame >= 0) {
    add(turn_frame, "fastest head turn (" +
                        std::to_string(static_cast<int>(std::lround(turn_rate * 180.0 / M_PI))) +
                        " deg/s)");
  }
  const fs::path events = truth_dir.empty() ? fs::path() : truth_dir / "events.csv";
  if (!events.empty() && fs::is_regular_file(events)) {
    const CsvTable table = ReadCsv(events);
    const int frame_column = table.Column("frame");
    const int event_column = table.Column("event");
    const int last_frame = frames.empty() ? -1 : frames.back().frame;
    for (size_t r = 0; r < table.rows.size(); ++r) {
      const int frame = static_cast<int>(table.Integer(r, frame_column));
      if (frame > last_frame) continue;
      add(frame, "truth event: " + table.Text(r, event_column));
    }
  }
  std::sort(stills.begin(), stills.end(),
            [](const ReportStill& a, const ReportStill& b) { return a.frame < b.frame; });
  return stills;
}

}  // namespace facecap
