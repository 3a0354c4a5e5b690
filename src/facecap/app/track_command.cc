// facecap track TAKE --out DIR: the whole capture of a take folder (issue 9), every output of
// DESIGN.md's Contracts (pipeline/take_tracking.h lists them with their columns).

#include <iostream>

#include "facecap/app/commands.h"
#include "facecap/pipeline/take_tracking.h"

namespace facecap::app {

void AddTrackCommand(CLI::App& app) {
  CLI::App* track = app.add_subcommand(
      "track",
      "Track a take folder: markers, head pose, muscles, eyes, face.glb, face.mp4, "
      "report.html, viewer.html.");
  struct Arguments {
    std::string take;
    std::string out;
    bool debug = false;
    bool no_video = false;
    int threads = 1;
    int frames = 0;
    double fps = 30;
  };
  auto args = std::make_shared<Arguments>();
  track->add_option("TAKE", args->take, "take folder (rig.yaml, cam0.mkv ..., layout.yaml)")
      ->required();
  track->add_option("--out", args->out, "result folder to write")->required();
  track->add_flag("--debug", args->debug, "also write detections.csv and points3d.csv");
  track->add_option("--threads", args->threads, "threads for the per-camera marker extraction")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  track->add_option("--frames", args->frames, "track only the first N frame-sets (0: all)")
      ->capture_default_str();
  track->add_option("--fps", args->fps, "the take's frame rate")->capture_default_str();
  track->add_flag("--no-video", args->no_video, "skip face.mp4 (and the report's stills)");
  track->callback([args] {
    TrackTakeOptions options;
    options.pipeline.threads = args->threads;
    options.pipeline.keep_details = args->debug;
    options.debug = args->debug;
    options.max_frames = args->frames;
    options.fps = args->fps;
    options.write_video = !args->no_video;
    const nlohmann::ordered_json summary = TrackTake(args->take, args->out, options);
    std::cout << "facecap track: " << summary["frames"] << " frame-sets, "
              << summary["discarded_frames"] << " discarded, cases " << summary["cases"].dump()
              << ", " << summary["frame_sets_per_s"].get<double>() << " frame-sets/s; results in "
              << args->out << "\n";
    for (const auto& note : summary["notes"])
      std::cout << "  note: " << note.get<std::string>() << "\n";
  });
}

}  // namespace facecap::app
