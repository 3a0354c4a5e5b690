// facecap face info [--rig FILE --obj FILE]: counts, marker groups, muscles and the condition
// number of the basis M (Eq. 5). facecap face export --expression NAME --out face.obj: the
// deformed face with its markers as discs, for a look in any 3-D viewer.

#include <unistd.h>

#include <Eigen/SVD>
#include <iomanip>
#include <iostream>
#include <map>

#include "facecap/app/commands.h"
#include "facecap/face/deformation.h"
#include "facecap/face/expressions.h"
#include "facecap/face/face_model.h"
#include "facecap/util/error.h"

namespace facecap::app {
namespace {

struct FaceSource {
  std::string obj;
  std::string rig;
};

void AddFaceSourceOptions(CLI::App* command, FaceSource& source) {
  command->add_option("--obj", source.obj, "head mesh (OBJ); default: the built-in default head");
  command->add_option("--rig", source.rig,
                      "face rig (YAML) for the mesh; default: the built-in default rig");
}

FaceModel LoadFace(const FaceSource& source) {
  if (source.obj.empty() && source.rig.empty()) return DefaultFaceModel();
  if (source.rig.empty()) throw BadInput("--obj", "needs --rig", "a mesh needs its face rig");
  if (source.obj.empty()) {
    // A rig for the default head: the generated mesh with the user's muscles and markers.
    const FaceModel base = DefaultFaceModel();
    const std::filesystem::path temporary =
        std::filesystem::temp_directory_path() /
        ("facecap_default_head_" + std::to_string(::getpid()) + ".obj");
    WriteObj(temporary, base.neutral_mesh, base.neutral_mesh.vertices);
    FaceModel model = LoadFaceModel(temporary, source.rig);
    std::filesystem::remove(temporary);
    return model;
  }
  return LoadFaceModel(source.obj, source.rig);
}

void PrintInfo(const FaceModel& model, std::ostream& out) {
  const Mesh& mesh = model.neutral_mesh;
  Eigen::Vector3d low = mesh.vertices.front(), high = low;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    low = low.cwiseMin(v);
    high = high.cwiseMax(v);
  }
  out << std::fixed << std::setprecision(1);
  out << "mesh: " << mesh.vertices.size() << " vertices, " << mesh.triangles.size()
      << " triangles, " << high.x() - low.x() << " x " << high.y() - low.y() << " x "
      << high.z() - low.z() << " mm (width x height x depth)\n";
  std::map<std::string, int> groups;
  for (const Marker& m : model.layout.markers) ++groups[m.group];
  out << "markers: " << model.layout.markers.size() << "\n";
  for (const auto& [group, count] : groups) out << "  " << group << ": " << count << "\n";
  out << "contractions: " << ContractionCount(model.muscles) << " (" << model.muscles.muscles.size()
      << " muscles, mouth_open, eyelid_left, eyelid_right)\n";
  for (const std::string& name : ContractionNames(model.muscles)) out << "  " << name << "\n";
  const Eigen::MatrixXd basis = MarkerBasis(model);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(basis);
  out << std::setprecision(2) << "basis M: " << basis.rows() << " x " << basis.cols() << ", rank "
      << svd.rank() << ", condition number " << ConditionNumber(basis) << "\n";
}

}  // namespace

void AddFaceCommand(CLI::App& app) {
  CLI::App* face = app.add_subcommand("face", "Inspect and export the muscle-based face model.");
  face->require_subcommand(1);

  auto info_source = std::make_shared<FaceSource>();
  CLI::App* info = face->add_subcommand(
      "info", "Print the face's mesh, marker groups, muscles and the condition number of M.");
  AddFaceSourceOptions(info, *info_source);
  info->callback([info_source] { PrintInfo(LoadFace(*info_source), std::cout); });

  auto export_source = std::make_shared<FaceSource>();
  auto expression = std::make_shared<std::string>("neutral");
  auto out = std::make_shared<std::string>();
  auto sequential = std::make_shared<bool>(false);
  CLI::App* export_command = face->add_subcommand(
      "export", "Write the face in a named expression, with its markers as discs, as OBJ.");
  AddFaceSourceOptions(export_command, *export_source);
  std::string names;
  for (const std::string& name : ExpressionNames()) names += (names.empty() ? "" : ", ") + name;
  export_command->add_option("--expression", *expression, "one of " + names);
  export_command->add_option("--out", *out, "OBJ file to write")->required();
  export_command->add_flag("--sequential", *sequential,
                           "deform muscle after muscle (default: linear)");
  export_command->callback([export_source, expression, out, sequential] {
    const FaceModel model = LoadFace(*export_source);
    const DeformedFace face = Deform(model, NamedExpression(model.muscles, *expression),
                                     *sequential ? DeformMode::kSequential : DeformMode::kLinear);
    std::vector<ObjDisc> discs;
    for (size_t i = 0; i < model.layout.markers.size(); ++i) {
      const Marker& m = model.layout.markers[i];
      discs.push_back({"marker_" + m.name, face.marker_positions[i], face.marker_normals[i],
                       0.5 * m.diameter_mm});
    }
    WriteObj(*out, model.neutral_mesh, face.vertices, discs);
    std::cout << "wrote " << *out << " (" << *expression << ", " << discs.size() << " markers)\n";
  });
}

}  // namespace facecap::app
