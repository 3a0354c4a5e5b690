// facecap simulate: synthetic takes with ground truth (issue 4). The calibration preset renders
// a board through many poses; the face presets render the marker-carrying face performing.

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "facecap/app/commands.h"
#include "facecap/camera/rig_io.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/sim/calibration_take.h"
#include "facecap/sim/face_performer.h"
#include "facecap/sim/face_take.h"
#include "facecap/util/error.h"

namespace facecap::app {
namespace {

struct SimulateArguments {
  std::string preset = "standard";
  std::string rig = "paper";
  int cameras = 0;
  std::string resolution = "640x480";
  double fps = 30;
  int frames = 300;
  uint64_t seed = 1;
  std::string format;
  std::string face;
  std::string face_obj;
  std::string board = "checkerboard:9x6:25";
  int views = 24;
  std::string out;
};

StandardRigOptions ParseResolution(const std::string& text) {
  StandardRigOptions options;
  char x = 0, tail = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &options.image_width, &x, &options.image_height,
                  &tail) != 3 ||
      (x != 'x' && x != 'X')) {
    throw BadInput("--resolution '" + text + "'", "must read WIDTHxHEIGHT", "e.g. 640x480");
  }
  // The paper's 1200 px focal length belongs to 640x480; keep the field of view at other sizes.
  options.focal_px = 1200.0 * options.image_width / 640.0;
  options.Check();
  return options;
}

// --rig paper (three cameras as in the paper), --cameras N (an arc), or a rig.yaml to try.
Rig MakeRig(const SimulateArguments& args, StandardRigOptions* rig_options) {
  *rig_options = ParseResolution(args.resolution);
  if (args.cameras != 0) {
    if (args.cameras < 2) throw BadInput("--cameras", "must be at least 2");
    return MakeArcRig(args.cameras, *rig_options);
  }
  if (args.rig == "paper") return MakePaperRig(*rig_options);
  return ReadRig(args.rig);
}

void RunSimulate(const SimulateArguments& args) {
  if (args.out.empty()) throw BadInput("--out", "is required", "give the take folder to write");
  StandardRigOptions rig_options;
  const Rig rig = MakeRig(args, &rig_options);
  if (args.preset == "calibration") {
    CalibrationTakeOptions options;
    options.board = args.board;
    options.views = args.views;
    options.seed = args.seed;
    options.format = ParseFrameFormat(args.format.empty() ? "png" : args.format);
    options.target_in_rig = StandardRigTargetInRig(rig, rig_options);
    WriteCalibrationTake(rig, options, args.out);
    std::cout << "facecap simulate: wrote a calibration take of " << options.views
              << " board views seen by " << rig.size() << " cameras to " << args.out << "\n";
    return;
  }
  if (args.preset != "standard" && args.preset != "stress") {
    throw BadInput("--preset '" + args.preset + "'", "unknown preset",
                   "use standard, stress or calibration");
  }
  FaceTakeOptions options = args.preset == "stress" ? FaceTakeOptions::Stress() : FaceTakeOptions();
  options.fps = args.fps;
  options.frames = args.frames;
  options.seed = args.seed;
  options.format = ParseFrameFormat(args.format.empty() ? "mkv" : args.format);
  options.target_in_rig = StandardRigTargetInRig(rig, rig_options);
  // At low frame rates the exposure cannot exceed the frame time.
  options.exposure_s = std::min(options.exposure_s, 1.0 / options.fps);
  const FacePerformer performer(LoadSimulatedFace(args.face, args.face_obj));
  WriteFaceTake(
      rig, performer, options,
      [&performer](const std::filesystem::path& path) { performer.WriteLayout(path); }, args.out);
  std::cout << "facecap simulate: wrote a " << args.preset << " take of " << args.frames
            << " frame-sets from " << rig.size() << " cameras, " << performer.markers().size()
            << " markers, to " << args.out << "\n";
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  CLI::App* simulate = app.add_subcommand(
      "simulate", "Render a synthetic take with ground truth (truth/ in the take folder).");
  auto args = std::make_shared<SimulateArguments>();
  simulate->add_option("--preset", args->preset, "standard, stress or calibration")
      ->capture_default_str();
  simulate->add_option("--rig", args->rig, "paper (three cameras as in the paper) or a rig.yaml")
      ->capture_default_str();
  simulate->add_option("--cameras", args->cameras, "N cameras on an arc instead of --rig");
  simulate->add_option("--resolution", args->resolution, "image size WIDTHxHEIGHT")
      ->capture_default_str();
  simulate->add_option("--fps", args->fps, "frames per second")->capture_default_str();
  simulate->add_option("--frames", args->frames, "number of frame-sets")->capture_default_str();
  simulate->add_option("--seed", args->seed, "random seed: the same seed gives the same bytes")
      ->capture_default_str();
  simulate->add_option("--format", args->format,
                       "mkv (one FFV1 video per camera) or png (image folders); default mkv, "
                       "png for the calibration preset");
  simulate->add_option("--face", args->face,
                       "face rig (YAML: muscles and markers); default: the built-in face");
  simulate->add_option("--face-obj", args->face_obj,
                       "head mesh (OBJ) for --face; default: the built-in head");
  simulate
      ->add_option("--board", args->board,
                   "calibration board: checkerboard:COLSxROWS:SQUARE_MM or "
                   "charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICTIONARY")
      ->capture_default_str();
  simulate->add_option("--views", args->views, "board poses (calibration preset)")
      ->capture_default_str();
  simulate->add_option("--out", args->out, "take folder to write")->required();
  simulate->callback([args] { RunSimulate(*args); });
}

}  // namespace facecap::app
