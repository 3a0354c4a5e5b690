#include "facecap/face/face_rig_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "facecap/face/deformation.h"
#include "facecap/face/expressions.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

fs::path TestDir() {
  const fs::path dir = fs::temp_directory_path() / ("facecap_rig_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

const FaceModel& Default() {
  static const FaceModel model = DefaultFaceModel();
  return model;
}

TEST(FaceRig, CompiledInRigIsTheRepositoryFile) {
  const char* source = std::getenv("FACECAP_SOURCE_DIR");
  ASSERT_NE(source, nullptr) << "FACECAP_SOURCE_DIR is set by CTest";
  EXPECT_EQ(DefaultFaceRigText(), ReadText(fs::path(source) / "data/faces/default/rig.yaml"));
}

TEST(FaceRig, LayoutWriteReadIsExact) {
  const fs::path path = TestDir() / "layout.yaml";
  WriteLayout(Default().layout, path);
  const MarkerLayout read = ReadLayout(path);
  ASSERT_EQ(read.markers.size(), Default().layout.markers.size());
  for (size_t i = 0; i < read.markers.size(); ++i) {
    const Marker& a = Default().layout.markers[i];
    const Marker& b = read.markers[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.group, b.group);
    EXPECT_EQ(a.role, b.role);
    EXPECT_EQ(a.diameter_mm, b.diameter_mm);
    EXPECT_EQ(a.triangle, b.triangle);
    EXPECT_EQ(a.barycentric, b.barycentric) << a.name;
  }
}

TEST(FaceRig, UserObjAndRigRoundTrip) {
  const fs::path dir = TestDir();
  const FaceModel& model = Default();
  WriteObj(dir / "head.obj", model.neutral_mesh, model.neutral_mesh.vertices);
  WriteFaceRig(model, dir / "rig.yaml");
  const FaceModel loaded = LoadFaceModel(dir / "head.obj", dir / "rig.yaml");
  EXPECT_EQ(loaded.neutral_mesh.vertices, model.neutral_mesh.vertices);
  EXPECT_EQ(loaded.neutral_mesh.triangles, model.neutral_mesh.triangles);
  ASSERT_EQ(loaded.muscles.muscles.size(), model.muscles.muscles.size());
  for (size_t j = 0; j < model.muscles.muscles.size(); ++j) {
    EXPECT_EQ(loaded.muscles.muscles[j].name, model.muscles.muscles[j].name);
    EXPECT_EQ(loaded.muscles.muscles[j].attachment_mm, model.muscles.muscles[j].attachment_mm);
    EXPECT_EQ(loaded.muscles.muscles[j].falloff_end_mm, model.muscles.muscles[j].falloff_end_mm);
  }
  EXPECT_EQ(loaded.muscles.jaw.hinge_mm, model.muscles.jaw.hinge_mm);
  EXPECT_EQ(loaded.muscles.eyelid_right.center_mm, model.muscles.eyelid_right.center_mm);
  ASSERT_EQ(loaded.layout.markers.size(), model.layout.markers.size());
  // Same face, same deformation: markers land on the same surface points.
  const Eigen::VectorXd c = NamedExpression(model.muscles, "happiness");
  const DeformedFace a = Deform(model, c, DeformMode::kSequential);
  const DeformedFace b = Deform(loaded, c, DeformMode::kSequential);
  for (size_t i = 0; i < a.marker_positions.size(); ++i) {
    EXPECT_EQ(loaded.layout.markers[i].name, model.layout.markers[i].name);
    EXPECT_LT((a.marker_positions[i] - b.marker_positions[i]).norm(), 1e-6)
        << model.layout.markers[i].name;
  }
}

// Writes the default rig with one line changed and loads it with the default mesh.
std::string LoadError(const std::string& pattern, const std::string& replacement) {
  const fs::path dir = TestDir();
  const FaceModel& model = Default();
  const std::string text = DefaultFaceRigText();
  const std::string changed = std::regex_replace(text, std::regex(pattern), replacement,
                                                 std::regex_constants::format_first_only);
  EXPECT_NE(changed, text) << pattern;
  std::ofstream(dir / "changed.yaml") << changed;
  WriteObj(dir / "head.obj", model.neutral_mesh, model.neutral_mesh.vertices);
  try {
    LoadFaceModel(dir / "head.obj", dir / "changed.yaml");
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    return error.what();
  }
  ADD_FAILURE() << "expected the rig to be rejected";
  return "";
}

TEST(FaceRig, RejectsAMarkerOffTheMeshNamingIt) {
  // Lift the brow marker 5 mm off the skin.
  const std::string message = LoadError(
      R"(name: brow_middle_left,(.*)position_mm: \[ ([-0-9.]+), ([-0-9.]+), ([-0-9.]+) \])",
      "name: brow_middle_left,$1position_mm: [ $2, $3, 200 ]");
  EXPECT_NE(message.find("brow_middle_left"), std::string::npos) << message;
  EXPECT_NE(message.find("position_mm"), std::string::npos) << message;
  EXPECT_NE(message.find("changed.yaml"), std::string::npos) << message;
}

TEST(FaceRig, RejectsAFalloffEndBeforeItsStartNamingTheMuscle) {
  const std::string message = LoadError(R"(name: labii_nasi_right,([^}]*)falloff_end_mm: [0-9.]+)",
                                        "name: labii_nasi_right,$1falloff_end_mm: 3.0");
  EXPECT_NE(message.find("labii_nasi_right"), std::string::npos) << message;
  EXPECT_NE(message.find("falloff_end_mm"), std::string::npos) << message;
}

TEST(FaceRig, RejectsAMissingFieldNamingIt) {
  const std::string message = LoadError(R"(, strength_mm: [0-9.]+ \})", " }");
  EXPECT_NE(message.find("strength_mm"), std::string::npos) << message;
  EXPECT_NE(message.find("zygomatic_major_left"), std::string::npos) << message;
}

}  // namespace
}  // namespace facecap
