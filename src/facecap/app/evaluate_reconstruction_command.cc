// facecap evaluate-reconstruction TAKE: the reconstruction of a simulated take (marker
// extraction, correspondence, triangulation; paper 3.3-3.4) held against its truth, the figures
// of issue 7 item 5 as one JSON line: the share of the markers seen by two or more cameras that
// were reconstructed, the share of wrong correspondences, false points per frame, and the 3-D
// RMS error beside that of the same triangulation given the true correspondences.

#include <iostream>
#include <nlohmann/json.hpp>

#include "facecap/app/commands.h"
#include "facecap/recon/reconstruction_evaluation.h"

namespace facecap::app {

void AddEvaluateReconstructionCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "evaluate-reconstruction",
      "Reconstruct every frame-set of a simulated take and hold the 3-D points against its "
      "truth/ (issue 7's figures); prints one JSON line.");
  struct Arguments {
    std::string take;
    TakeEvaluationOptions options;
  };
  auto args = std::make_shared<Arguments>();
  CorrespondenceOptions& correspondence = args->options.reconstruction.correspondence;
  TriangulationOptions& triangulation = args->options.reconstruction.triangulation;
  command->add_option("TAKE", args->take, "a take folder written by facecap simulate")->required();
  command->add_option("--frames", args->options.max_frames, "frame-sets to evaluate (0: all)")
      ->capture_default_str();
  command
      ->add_option("--epipolar-tolerance", correspondence.epipolar_tolerance_px,
                   "largest distance of a detection from its partner's epipolar segment (px)")
      ->capture_default_str();
  command
      ->add_option("--min-depth", correspondence.depth_range.near_mm,
                   "working depth range from camera 0, near end (mm)")
      ->capture_default_str();
  command
      ->add_option("--max-depth", correspondence.depth_range.far_mm,
                   "working depth range from camera 0, far end (mm)")
      ->capture_default_str();
  command
      ->add_option("--max-reprojection", triangulation.max_reprojection_px,
                   "a point above this RMS reprojection error is retried without its worst view, "
                   "then rejected (px)")
      ->capture_default_str();
  command
      ->add_option("--max-pair-isolation", args->options.reconstruction.max_pair_isolation_mm,
                   "a point of two views farther than this from every other point is dropped, in "
                   "frames of 20 points or more (mm; 0: off)")
      ->capture_default_str();
  command
      ->add_option("--point-match-mm", args->options.evaluation.point_match_mm,
                   "a point matches a truth marker within this distance")
      ->capture_default_str();
  command->callback([args] {
    args->options.show_progress = true;
    const ReconstructionEvaluation result = EvaluateReconstructionOnTake(args->take, args->options);
    nlohmann::ordered_json line;
    line["frames"] = result.frames;
    line["detections"] = result.detections;
    line["spurious_detections"] = result.spurious_detections;
    line["markers_in_two_views"] = result.markers_in_two_views;
    line["reconstructed_fraction"] = result.ReconstructedFraction();
    nlohmann::ordered_json bands = nlohmann::ordered_json::array();
    for (int band = 0; band < kViewAngleBands; ++band) {
      bands.push_back({{"from_deg", kViewAngleBandEdgesDeg[band]},
                       {"to_deg", kViewAngleBandEdgesDeg[band + 1]},
                       {"markers", result.markers_in_two_views_by_angle[band]},
                       {"reconstructed", result.markers_reconstructed_by_angle[band]},
                       {"fraction", result.ReconstructedFractionInBand(band)}});
    }
    line["reconstructed_by_second_view_angle"] = bands;
    line["points"] = result.points;
    line["wrong_correspondence_fraction"] = result.WrongCorrespondenceFraction();
    line["false_points_per_frame"] = result.FalsePointsPerFrame();
    line["rms_mm"] = result.RmsErrorMm();
    line["reference_rms_mm"] = result.ReferenceRmsErrorMm();
    line["rms_ratio"] = result.RmsRatio();
    std::cout << line.dump() << "\n";
  });
}

}  // namespace facecap::app
