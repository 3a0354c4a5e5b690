#pragma once

// The face model facecap tracks and re-animates (paper section 5.1): a neutral mesh, the markers
// on it and the muscle rig that deforms it, all in the face frame (origin at the head's centre
// at eye level, x toward the subject's left, y up, z out through the nose; mm).

#include <filesystem>
#include <string>

#include "facecap/face/marker_layout.h"
#include "facecap/face/mesh.h"
#include "facecap/face/muscle_rig.h"

namespace facecap {

struct FaceModel {
  Mesh neutral_mesh;
  MarkerLayout layout;
  MuscleRig muscles;
};

// The default face: the generated default head (MakeDefaultHeadMesh) with the default rig
// (data/faces/default/rig.yaml, compiled into the library so that it works from any folder).
FaceModel DefaultFaceModel();

// A user's head: an OBJ mesh plus a face rig file (face_rig_io.h) that places muscles and
// markers on it. Throws facecap::Error (kBadInput) naming the file and the field.
FaceModel LoadFaceModel(const std::filesystem::path& obj_path,
                        const std::filesystem::path& rig_path);

// The default rig file's text, as compiled in.
const std::string& DefaultFaceRigText();

}  // namespace facecap
