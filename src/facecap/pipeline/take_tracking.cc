#include "facecap/pipeline/take_tracking.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "facecap/face/deformation.h"
#include "facecap/face/marker_layout.h"
#include "facecap/io/c3d.h"
#include "facecap/io/csv.h"
#include "facecap/io/frame_set_prefetcher.h"
#include "facecap/io/report_page.h"
#include "facecap/io/take_reader.h"
#include "facecap/io/trc.h"
#include "facecap/io/viewer_page.h"
#include "facecap/pipeline/evaluation.h"
#include "facecap/pipeline/output_folder.h"
#include "facecap/pipeline/result_files.h"
#include "facecap/recon/reconstruction_csv.h"
#include "facecap/render/face_video.h"
#include "facecap/render/mesh_renderer.h"
#include "facecap/track/tracking_output.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"
#include "facecap/util/progress.h"

namespace facecap {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// face.mp4: camera 0 with the tracked markers, beside the re-animated face seen from camera 0.
class FaceVideo {
 public:
  FaceVideo(const fs::path& path, const Camera& camera, const FaceModel& model, double fps)
      : camera_(camera),
        model_(model),
        deformer_(model),
        renderer_(camera),
        writer_(path, cv::Size(camera.image_width, camera.image_height), fps) {
    renderer_.SetTriangles(model.neutral_mesh.triangles);
  }

  void Write(const cv::Mat& image, const TrackedFrame& tracked, const SolvedFrame& solved) {
    if (solved.has_pose) pose_ = solved.rig_from_face;
    if (solved.has_expression) {
      if (contractions_.size() == 0)
        contractions_ = Eigen::VectorXd::Zero(solved.contractions.size());
      for (int j = 0; j < solved.contractions.size(); ++j) {
        if (std::isfinite(solved.contractions[j])) contractions_[j] = solved.contractions[j];
      }
    }
    std::vector<MarkerOverlay> overlays;
    for (const TrackedMarker& marker : tracked.markers) {
      if (!marker.valid()) continue;
      const std::optional<Eigen::Vector2d> pixel = camera_.Project(marker.position_in_rig);
      if (!pixel) continue;
      overlays.push_back({*pixel, marker.state == TrackedMarkerState::kRecovered ? 1
                                  : marker.state == TrackedMarkerState::kFilled  ? 2
                                                                                 : 0});
    }
    cv::Mat render;
    if (pose_) {
      if (contractions_.size() == 0) {
        contractions_ = Eigen::VectorXd::Zero(ContractionCount(model_.muscles));
      }
      const std::vector<Eigen::Vector3d> vertices =
          deformer_.DeformVertices(contractions_, DeformMode::kLinear);
      std::vector<Eigen::Vector3d> normals = VertexNormals(model_.neutral_mesh, vertices);
      std::vector<Eigen::Vector3d> positions_in_rig(vertices.size());
      for (size_t v = 0; v < vertices.size(); ++v) {
        positions_in_rig[v] = *pose_ * vertices[v];
        normals[v] = pose_->rotation * normals[v];
      }
      render = renderer_.Render(positions_in_rig, normals);
    } else {
      render = cv::Mat(image.size(), CV_8UC3, cv::Scalar(40, 33, 29));
    }
    std::string caption = "frame " + std::to_string(tracked.frame);
    if (tracked.labelled && !tracked.discarded) {
      caption += "  case " + std::to_string(static_cast<int>(tracked.tracking_case));
    } else if (tracked.discarded) {
      caption += "  discarded";
    }
    writer_.Write(image, overlays, render, caption);
  }

  void Close() { writer_.Close(); }

 private:
  const Camera& camera_;
  const FaceModel& model_;
  FaceDeformer deformer_;
  MeshRenderer renderer_;
  FaceVideoWriter writer_;
  std::optional<Rigid3> pose_;
  Eigen::VectorXd contractions_;
};

void WriteFramesCsv(const fs::path& path, const Rig& rig,
                    const std::vector<FrameSetResult>& results) {
  std::vector<std::string> header = {"frame", "time_s"};
  for (const Camera& camera : rig.cameras) header.push_back("detections_" + camera.name);
  for (const char* column : {"points3d", "reproj_rms_px", "case", "match_count", "fit_residual_mm",
                             "full_frame", "note"}) {
    header.push_back(column);
  }
  CsvWriter writer(path, header);
  std::vector<CsvField> row;
  for (const FrameSetResult& result : results) {
    row.clear();
    row.emplace_back(result.frame);
    row.emplace_back(result.time_s);
    for (int count : result.detections_per_camera) row.emplace_back(count);
    row.emplace_back(result.points);
    row.emplace_back(result.reprojection_rms_px);
    const bool served = result.tracked.labelled && !result.tracked.discarded;
    row.emplace_back(served ? static_cast<int>(result.tracked.tracking_case) : -1);
    row.emplace_back(result.tracked.match_count);
    row.emplace_back(result.solved ? result.expression.solve.residual_rms_mm
                                   : std::numeric_limits<double>::quiet_NaN());
    row.emplace_back(result.full_frame);
    // Why a frame was discarded, or which cases failed before one served.
    row.emplace_back(result.tracked.message);
    writer.AddRow(row);
  }
  writer.Close();
}

// --debug: every detection and 3-D point, streamed as the frames go (recon/reconstruction_csv.h).
class DebugTables {
 public:
  explicit DebugTables(const OutputFolder& folder)
      : detections_(folder / "detections.csv"), points_(folder / "points3d.csv") {}

  void Add(const FrameSetResult& result) {
    for (size_t c = 0; c < result.detections.size(); ++c) {
      detections_.AddImage(result.frame, static_cast<int>(c), result.detections[c]);
    }
    points_.AddFrame(result.frame, result.reconstruction);
  }
  void Close() {
    detections_.Close();
    points_.Close();
  }

 private:
  DetectionsCsvWriter detections_;
  Points3dCsvWriter points_;
};

}  // namespace

void TrackTakeOptions::Check() const {
  pipeline.Check();
  if (!(fps > 0) || !std::isfinite(fps)) throw BadInput("--fps", "must be > 0");
  if (max_frames < 0) throw BadInput("--frames", "must be >= 0 (0: every frame)");
}

FaceModel TakeFaceModel(const fs::path& layout_path) {
  FaceModel model = DefaultFaceModel();
  if (!layout_path.empty()) {
    MarkerLayout layout = ReadLayout(layout_path);
    CheckLayout(layout, model.neutral_mesh, layout_path.string());
    model.layout = std::move(layout);
  }
  return model;
}

nlohmann::ordered_json TrackTake(const fs::path& take, const fs::path& out,
                                 const TrackTakeOptions& options) {
  options.Check();
  const auto total_start = Clock::now();
  TakeReader reader(take);
  const Rig& rig = reader.rig();
  OutputFolder folder(out);
  const FaceModel model = TakeFaceModel(reader.layout_path() ? *reader.layout_path() : fs::path());
  FrameSetProcessor processor(rig, model, options.pipeline);
  const fs::path truth_dir = fs::is_directory(take / "truth") ? take / "truth" : fs::path();

  std::vector<std::string> notes = reader.notes();
  std::unique_ptr<FaceVideo> video;
  if (options.write_video) {
    try {
      video = std::make_unique<FaceVideo>(folder / "face.mp4", rig.cameras[0], model, options.fps);
    } catch (const Error& error) {
      if (error.kind() == ErrorKind::kBadInput) throw;
      notes.push_back(std::string("face.mp4 not written: ") + error.what());
    }
  }
  std::optional<DebugTables> debug;
  if (options.debug) debug.emplace(folder);

  const int frames = options.max_frames > 0 ? std::min(options.max_frames, reader.frame_count())
                                            : reader.frame_count();
  if (frames == 0) throw BadInput(take.string(), "has no frames");
  std::vector<FrameSetResult> results;
  std::vector<TrackedFrame> tracked;
  std::vector<SolvedFrame> solved;
  results.reserve(frames);
  double read_s = 0, video_s = 0;
  double reprojection_sum_squares = 0;
  int64_t reprojection_points = 0;
  int full_frame_sets = 0;
  std::optional<ProgressBar> progress;
  if (options.show_progress) progress.emplace("track", frames, "frame-sets");
  // Decoding runs ahead on threads of its own; read_s is the time spent waiting for it.
  FrameSetPrefetcher prefetcher(reader, frames);
  for (int f = 0; f < frames; ++f) {
    auto start = Clock::now();
    const std::vector<cv::Mat> images = prefetcher.Next();
    read_s += SecondsSince(start);
    FrameSetResult result = processor.Process(f, f / options.fps, images);
    reprojection_sum_squares +=
        result.reprojection_rms_px * result.reprojection_rms_px * result.points;
    reprojection_points += result.points;
    full_frame_sets += result.full_frame;

    SolvedFrame frame;
    frame.frame = f;
    frame.time_s = result.time_s;
    frame.has_pose = result.tracked.labelled && !result.tracked.discarded;
    frame.rig_from_face = result.tracked.rig_from_face;
    frame.has_expression = result.solved;
    frame.contractions = result.expression.contractions;
    frame.fit_residual_mm = result.expression.solve.residual_rms_mm;
    if (video) {
      start = Clock::now();
      video->Write(images[0], result.tracked, frame);
      video_s += SecondsSince(start);
    }
    if (debug) debug->Add(result);
    result.detections.clear();
    result.reconstruction = {};
    // Why tracking has not started yet, once, so that a take that never labels says why.
    if (!result.tracked.labelled && !result.tracked.discarded && f == 0) {
      notes.push_back("frame 0 not labelled: " + result.tracked.message);
    }
    tracked.push_back(result.tracked);
    solved.push_back(std::move(frame));
    results.push_back(std::move(result));
    if (progress) progress->Update(f + 1);
  }
  if (progress) progress->Finish();
  const double processing_s = SecondsSince(total_start);

  const auto write_start = Clock::now();
  const MarkerTemplate& layout = processor.layout();
  WriteLayout(model.layout, folder / "layout.yaml");
  WriteMarkersCsv(folder / "markers.csv", layout, tracked);
  const MarkerTrajectories trajectories = ToMarkerTrajectories(layout, tracked, options.fps);
  WriteC3d(trajectories, folder / "markers.c3d");
  WriteTrc(trajectories, folder / "markers.trc");
  WriteHeadPoseCsv(folder / "head_pose.csv", tracked);
  WriteEyesCsv(folder / "eyes.csv", tracked);
  WriteMusclesCsv(folder / "muscles.csv", processor.solver().contraction_names(), solved);
  WriteFramesCsv(folder / "frames.csv", rig, results);
  if (debug) debug->Close();
  WriteFaceGlb(model, solved, options.fps, folder / "face.glb");
  if (video) {
    const auto start = Clock::now();
    video->Close();
    video_s += SecondsSince(start);
  }

  const StageTimes& times = processor.times();
  const double pipeline_s = times.detect_s + times.reconstruct_s + times.track_s + times.solve_s;
  nlohmann::ordered_json summary;
  summary["take"] = take.string();
  const nlohmann::json tracking = TrackingSummaryToJson(processor.tracker().summary());
  for (const auto& [key, value] : tracking.items()) summary[key] = value;

  summary["fps"] = options.fps;
  summary["cameras"] = rig.cameras.size();
  summary["markers"] = layout.size();
  summary["full_frame_sets"] = full_frame_sets;
  summary["window_frame_sets"] = frames - full_frame_sets;
  summary["reprojection_rms_px"] =
      reprojection_points == 0 ? 0.0 : std::sqrt(reprojection_sum_squares / reprojection_points);
  summary["frame_sets_per_s"] = pipeline_s > 0 ? frames / pipeline_s : 0.0;
  summary["threads"] = options.pipeline.threads;
  summary["time_s"] = {{"read", read_s},
                       {"detect", times.detect_s},
                       {"reconstruct", times.reconstruct_s},
                       {"track", times.track_s},
                       {"solve", times.solve_s},
                       {"video", video_s},
                       {"processing", processing_s}};
  summary["notes"] = notes;
  if (!truth_dir.empty()) {
    summary["errors"] = EvaluateResult(folder.staging(), truth_dir, folder / "layout.yaml");
    summary["errors"].erase("result");
    summary["errors"].erase("truth");
  }
  const auto write_summary = [&] {
    summary["time_s"]["write"] = SecondsSince(write_start);
    summary["time_s"]["total"] = SecondsSince(total_start);
    WriteFileAtomically(folder / "summary.json",
                        [&](std::ostream& stream) { stream << summary.dump(2) << "\n"; });
  };
  write_summary();

  ReportPageInput report;
  report.title = "facecap track: " + take.filename().string();
  report.result_dir = folder.staging();
  report.truth_dir = truth_dir;
  if (video) {
    report.stills = KeyEventStills(processor.solver().contraction_names(), solved, truth_dir);
  }
  WriteReportPage(report);
  ViewerPageInput viewer;
  viewer.title = report.title;
  viewer.rig = &rig;
  viewer.markers = &trajectories;
  viewer.face_glb = folder / "face.glb";
  WriteViewerPage(viewer, folder / "viewer.html");
  write_summary();  // With the time the pages took.
  folder.Commit();
  return summary;
}

}  // namespace facecap
