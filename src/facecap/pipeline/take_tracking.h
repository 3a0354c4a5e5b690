#pragma once

// `facecap track TAKE --out DIR`: a take folder streamed frame-set by frame-set through the
// stages (frame_set_processor.h) into every output of DESIGN.md's Contracts:
//
//   markers.csv    frame,time_s,marker,x_mm,y_mm,z_mm,status (rig frame; measured, recovered,
//                  filled; a missing marker has no row)
//   markers.c3d, markers.trc   the same trajectories (missing: C3D residual -1, TRC empty)
//   head_pose.csv  frame,time_s,rx,ry,rz,tx_mm,ty_mm,tz_mm,case (rig_from_face; case 0 initial
//                  stage, 1-3 the paper's cases)
//   muscles.csv    frame,time_s,<muscles...>,mouth_open,eyelid_left,eyelid_right,fit_residual_mm
//   eyes.csv       frame,time_s,left_status,right_status,left_ratio,right_ratio
//   frames.csv     frame,time_s,detections_<camera>...,points3d,reproj_rms_px,case,
//                  match_count,fit_residual_mm,full_frame (case -1: not labelled or discarded)
//   summary.json   frames, discarded_frames, cases, recoveries, time per stage, reprojection
//                  RMS, fps (the take's), frame_sets_per_s, errors against truth/ when present
//   layout.yaml    the layout tracked
//   face.glb, face.mp4, report.html, viewer.html
//   with --debug:  detections.csv and points3d.csv (recon/reconstruction_csv.h)
//
// All outputs are written into a staging folder moved into place at the end (output_folder.h):
// a failed run leaves no result folder that looks complete.

#include <filesystem>
#include <nlohmann/json.hpp>

#include "facecap/pipeline/frame_set_processor.h"

namespace facecap {

struct TrackTakeOptions {
  PipelineOptions pipeline;
  double fps = 30;     // The take's frame rate (time_s = frame / fps).
  int max_frames = 0;  // 0: every frame-set of the take.
  bool debug = false;
  bool write_video = true;
  bool show_progress = true;
  void Check() const;
};

// The face model a take is tracked with: the default face, its layout replaced by the take's
// layout.yaml when there is one. Throws facecap::Error (kBadInput) naming layout.yaml and the
// marker when a marker does not lie on the default mesh.
FaceModel TakeFaceModel(const std::filesystem::path& layout_path);

// Runs the whole job; returns summary.json's content. Throws facecap::Error (kBadInput) for a
// take that cannot be read (naming the file, camera and frame) or an output folder that cannot
// be written; nothing is left in `out` then.
nlohmann::ordered_json TrackTake(const std::filesystem::path& take,
                                 const std::filesystem::path& out,
                                 const TrackTakeOptions& options = {});

}  // namespace facecap
