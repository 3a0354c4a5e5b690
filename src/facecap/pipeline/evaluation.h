#pragma once

// Accuracy of a result folder against a simulated take's truth/ (issue 9 item 5): the same
// file formats on both sides (DESIGN.md, Contracts), joined by frame and marker name.
//
//  markers  position error (mm): RMS, max, per layout group, over the result's samples;
//  labels   a sample is right when within label_tolerance_mm of its own truth marker; an
//           identity swap is a sample within the tolerance of another marker's truth instead;
//  reacquisition  with truth/visibility.csv: each return of a marker into two or more views
//           after a gap, and whether the result labels it right within
//           reacquisition_window_frames of its return (issue 8: 3);
//  pose     rotation error (deg, angle of R_result^T R_truth) and translation error (mm);
//  muscles  RMS per contraction and over the muscles; mouth opening and eyelids apart;
//  eyes     share of eye-frames whose status agrees with truth (an unknown eye disagrees), the
//           unknown ones, and the share among the known ones.
// A section is left out when either side lacks its file.

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>

namespace facecap {

struct EvaluationOptions {
  double label_tolerance_mm = 1.5;
  int reacquisition_window_frames = 3;
  // Throws facecap::Error (kBadInput) unless the tolerance is > 0 and the window at least 1.
  void Check() const;
};

// `layout_path`: a layout.yaml giving the markers' groups (empty: groups left out). Throws
// facecap::Error (kBadInput) naming the folder when a folder is missing or the two share no
// file to compare.
nlohmann::ordered_json EvaluateResult(const std::filesystem::path& result_dir,
                                      const std::filesystem::path& truth_dir,
                                      const std::filesystem::path& layout_path,
                                      const EvaluationOptions& options = {});

// The tables of an evaluation, for a terminal.
void PrintEvaluation(const nlohmann::ordered_json& evaluation, std::ostream& out);

}  // namespace facecap
