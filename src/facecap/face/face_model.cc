#include "facecap/face/face_model.h"

#include <fstream>
#include <sstream>

#include "facecap/face/default_head.h"
#include "facecap/face/face_rig_io.h"
#include "facecap/util/error.h"

namespace facecap {

FaceModel DefaultFaceModel() {
  FaceModel model;
  model.neutral_mesh = MakeDefaultHeadMesh();
  ParseFaceRig(DefaultFaceRigText(), "default face rig (data/faces/default/rig.yaml)",
               model.neutral_mesh, model.muscles, model.layout);
  return model;
}

FaceModel LoadFaceModel(const std::filesystem::path& obj_path,
                        const std::filesystem::path& rig_path) {
  FaceModel model;
  model.neutral_mesh = ReadObj(obj_path);
  std::ifstream in(rig_path);
  if (!in) throw BadInput(rig_path.string(), "cannot be opened", "check the rig file's path");
  std::ostringstream text;
  text << in.rdbuf();
  ParseFaceRig(text.str(), rig_path.string(), model.neutral_mesh, model.muscles, model.layout);
  return model;
}

}  // namespace facecap
