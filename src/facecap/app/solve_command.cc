// facecap solve MARKERS --out DIR: the muscle solve from markers another system labelled
// (markers.csv or C3D), for users with existing data (issue 9 item 2).

#include <fstream>
#include <iostream>
#include <sstream>

#include "facecap/app/commands.h"
#include "facecap/face/default_head.h"
#include "facecap/face/face_model.h"
#include "facecap/face/face_rig_io.h"
#include "facecap/pipeline/marker_solve.h"
#include "facecap/util/error.h"

namespace facecap::app {

void AddSolveCommand(CLI::App& app) {
  CLI::App* solve = app.add_subcommand(
      "solve", "Solve muscle contractions from labelled markers (markers.csv or .c3d).");
  struct Arguments {
    std::string markers;
    std::string out;
    std::string face;
    std::string mesh;
    double fps = 30;
  };
  auto args = std::make_shared<Arguments>();
  solve->add_option("MARKERS", args->markers, "markers.csv or a C3D file")->required();
  solve->add_option("--out", args->out, "result folder to write")->required();
  solve->add_option("--face", args->face,
                    "face rig file (muscles and markers, face_rig_io.h) on the default head, or "
                    "on --mesh");
  solve->add_option("--mesh", args->mesh, "OBJ head mesh for --face");
  solve->add_option("--fps", args->fps, "frame rate when markers.csv gives no times")
      ->capture_default_str();
  solve->callback([args] {
    if (!args->mesh.empty() && args->face.empty()) {
      throw BadInput("--mesh", "needs --face", "give the face rig file placed on this mesh");
    }
    FaceModel model;
    if (args->face.empty()) {
      model = DefaultFaceModel();
    } else if (!args->mesh.empty()) {
      model = LoadFaceModel(args->mesh, args->face);
    } else {
      model.neutral_mesh = MakeDefaultHeadMesh();
      std::ifstream in(args->face);
      if (!in) throw BadInput(args->face, "cannot be opened", "check the face rig file's path");
      std::ostringstream text;
      text << in.rdbuf();
      ParseFaceRig(text.str(), args->face, model.neutral_mesh, model.muscles, model.layout);
    }
    SolveMarkersOptions options;
    options.fps = args->fps;
    const nlohmann::ordered_json summary = SolveMarkers(args->markers, args->out, model, options);
    std::cout << "facecap solve: " << summary["solved_frames"] << " of " << summary["frames"]
              << " frames solved from " << summary["labels"] << " labelled markers ("
              << summary["rigid_markers"] << " rigid); results in " << args->out << "\n";
  });
}

}  // namespace facecap::app
