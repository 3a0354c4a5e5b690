// facecap demo (what `make demo` runs): simulates the standard take, tracks it, writes every
// output, and prints a short summary of accuracy against truth and speed, and where to look.

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "facecap/app/commands.h"
#include "facecap/face/face_model.h"
#include "facecap/pipeline/standard_take.h"
#include "facecap/pipeline/take_tracking.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap::app {

void AddDemoCommand(CLI::App& app) {
  CLI::App* demo =
      app.add_subcommand("demo", "Simulate the standard take, track it and write every output.");
  struct Arguments {
    std::string out = "facecap-demo";
    int frames = 300;
    int threads = 2;
  };
  auto args = std::make_shared<Arguments>();
  demo->add_option("--out", args->out, "folder for the take and the results")
      ->capture_default_str();
  demo->add_option("--frames", args->frames, "frame-sets to simulate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  demo->add_option("--threads", args->threads, "threads for the per-camera marker extraction")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  demo->callback([args] {
    namespace fs = std::filesystem;
    using Clock = std::chrono::steady_clock;
    const fs::path dir(args->out);
    EnsureWritableDirectory(dir);
    const fs::path take = dir / "take";
    const fs::path result = dir / "result";
    const FaceModel model = DefaultFaceModel();

    const auto simulate_start = Clock::now();
    std::error_code error;
    fs::remove_all(take, error);
    WriteStandardTake(model, take, args->frames, /*show_progress=*/true);
    const double simulate_s = std::chrono::duration<double>(Clock::now() - simulate_start).count();

    const auto track_start = Clock::now();
    TrackTakeOptions options;
    options.pipeline.threads = args->threads;
    const nlohmann::ordered_json summary = TrackTake(take, result, options);
    const double track_s = std::chrono::duration<double>(Clock::now() - track_start).count();

    std::cout << std::fixed << std::setprecision(3);
    std::cout << "\nfacecap demo: " << summary["frames"] << " frame-sets of the standard take ("
              << summary["cameras"] << " cameras, " << summary["markers"] << " markers)\n";
    std::cout << "  simulated in " << simulate_s << " s, tracked in " << track_s << " s (pipeline "
              << summary["frame_sets_per_s"].get<double>()
              << " frame-sets/s, video decoding, face.mp4 and pages included in the "
                 "tracking time)\n";
    std::cout << "  discarded frames " << summary["discarded_frames"] << ", cases "
              << summary["cases"].dump() << ", recoveries " << summary["recoveries"].dump() << "\n";
    if (summary.contains("errors")) {
      const auto& errors = summary["errors"];
      if (errors.contains("markers")) {
        std::cout << "  markers: RMS " << errors["markers"]["rms_mm"].get<double>()
                  << " mm, labels right " << 100 * errors["labels"]["accuracy"].get<double>()
                  << " %, identity swaps " << errors["labels"]["identity_swaps"] << "\n";
      }
      if (errors.contains("pose")) {
        std::cout << "  head pose: RMS " << errors["pose"]["rotation_rms_deg"].get<double>()
                  << " deg, " << errors["pose"]["translation_rms_mm"].get<double>() << " mm\n";
      }
      if (errors.contains("muscles")) {
        std::cout << "  muscles: contraction RMS " << errors["muscles"]["rms"].get<double>()
                  << ", mouth opening RMS " << errors["muscles"]["mouth_open_rms"].get<double>()
                  << "\n";
      }
      if (errors.contains("eyes")) {
        std::cout << "  eyes: status agrees in "
                  << errors["eyes"]["agreement_percent"].get<double>() << " % of eye-frames\n";
      }
    }
    std::cout << "\nLook at:\n"
              << "  " << (result / "report.html").string() << "   plots, stills, errors\n"
              << "  " << (result / "viewer.html").string() << "   the face and markers in 3-D\n"
              << "  " << (result / "face.mp4").string() << "      camera 0 beside the face\n"
              << "  " << result.string()
              << "/   markers.csv/.c3d/.trc, head_pose.csv, "
                 "muscles.csv, eyes.csv, face.glb, summary.json\n"
              << "  " << take.string() << "/   the simulated take and its truth/\n";
  });
}

}  // namespace facecap::app
