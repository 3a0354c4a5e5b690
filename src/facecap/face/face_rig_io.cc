#include "facecap/face/face_rig_io.h"

#include <fstream>
#include <iomanip>
#include <sstream>

#include "facecap/face/yaml_fields.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

Jaw ReadJaw(const cv::FileNode& node, const std::string& where) {
  Jaw jaw;
  if (node.empty() || node.isNone()) throw BadInput(where + ": field 'jaw'", "is missing");
  const YamlFields f(node, where + ": jaw");
  jaw.hinge_mm = f.Vector3("hinge_mm");
  jaw.axis = f.Vector3Or("axis", jaw.axis);
  if (jaw.axis.norm() <= 0.0) throw BadInput(f.where() + ": field 'axis'", "is zero");
  jaw.axis.normalize();
  jaw.max_angle_rad = f.Double("max_angle_rad");
  jaw.lip_line_y_mm = f.Double("lip_line_y_mm");
  jaw.mouth_half_width_mm = f.Double("mouth_half_width_mm");
  jaw.inner_blend_mm = f.DoubleOr("inner_blend_mm", jaw.inner_blend_mm);
  jaw.outer_blend_mm = f.DoubleOr("outer_blend_mm", jaw.outer_blend_mm);
  jaw.back_fade_start_mm = f.DoubleOr("back_fade_start_mm", jaw.back_fade_start_mm);
  jaw.back_fade_end_mm = f.DoubleOr("back_fade_end_mm", jaw.back_fade_end_mm);
  return jaw;
}

Eyelid ReadEyelid(const cv::FileNode& node, const std::string& where) {
  const YamlFields f(node, where);
  Eyelid lid;
  lid.name = f.String("name");
  lid.center_mm = f.Vector3("center_mm");
  lid.half_width_mm = f.Double("half_width_mm");
  lid.upper_margin_rad = f.Double("upper_margin_rad");
  lid.lower_margin_rad = f.Double("lower_margin_rad");
  lid.upper_meet = f.DoubleOr("upper_meet", lid.upper_meet);
  lid.lower_meet = f.DoubleOr("lower_meet", lid.lower_meet);
  lid.upper_reach_rad = f.DoubleOr("upper_reach_rad", lid.upper_reach_rad);
  lid.lower_reach_rad = f.DoubleOr("lower_reach_rad", lid.lower_reach_rad);
  lid.fade_start_mm = f.DoubleOr("fade_start_mm", lid.fade_start_mm);
  lid.fade_end_mm = f.DoubleOr("fade_end_mm", lid.fade_end_mm);
  return lid;
}

}  // namespace

void ParseFaceRig(const std::string& text, const std::string& name, const Mesh& mesh,
                  MuscleRig& muscles, MarkerLayout& layout) {
  cv::FileStorage storage = OpenYaml(text, name, /*from_memory=*/true);
  const cv::FileNode root = storage.root();
  const YamlFields top(root, name);
  const double max_distance = top.DoubleOr("max_marker_distance_mm", kDefaultMaxMarkerDistanceMm);

  muscles = MuscleRig();
  const cv::FileNode muscle_nodes = storage["muscles"];
  if (!muscle_nodes.isSeq() || muscle_nodes.size() == 0) {
    throw BadInput(name + ": field 'muscles'", "must be a non-empty sequence of muscles");
  }
  for (int i = 0; i < static_cast<int>(muscle_nodes.size()); ++i) {
    const YamlFields first(muscle_nodes[i], name + ": muscle " + std::to_string(i));
    LinearMuscle m;
    m.name = first.String("name");
    const YamlFields f(muscle_nodes[i], first.where() + " '" + m.name + "'");
    m.attachment_mm = f.Vector3("attachment_mm");
    m.insertion_mm = f.Vector3("insertion_mm");
    m.zone_angle_rad = f.Double("zone_angle_rad");
    m.falloff_start_mm = f.Double("falloff_start_mm");
    m.falloff_end_mm = f.Double("falloff_end_mm");
    m.strength_mm = f.Double("strength_mm");
    muscles.muscles.push_back(m);
  }
  muscles.jaw = ReadJaw(storage["jaw"], name);
  const cv::FileNode lids = storage["eyelids"];
  if (!lids.isSeq() || lids.size() != 2) {
    throw BadInput(name + ": field 'eyelids'",
                   "must be a sequence of two eyelids (the subject's left, then right)");
  }
  muscles.eyelid_left = ReadEyelid(lids[0], name + ": eyelid 0");
  muscles.eyelid_right = ReadEyelid(lids[1], name + ": eyelid 1");
  CheckMuscleRig(muscles, name);

  layout = MarkerLayout();
  const cv::FileNode marker_nodes = storage["markers"];
  if (!marker_nodes.isSeq() || marker_nodes.size() == 0) {
    throw BadInput(name + ": field 'markers'", "must be a non-empty sequence of markers");
  }
  for (int i = 0; i < static_cast<int>(marker_nodes.size()); ++i) {
    const YamlFields first(marker_nodes[i], name + ": marker " + std::to_string(i));
    Marker marker;
    marker.name = first.String("name");
    const YamlFields f(marker_nodes[i], first.where() + " '" + marker.name + "'");
    marker.group = f.String("group");
    marker.role = f.String("role");
    marker.diameter_mm = f.Double("diameter_mm");
    const Eigen::Vector3d position = f.Vector3("position_mm");
    const SurfacePoint surface = NearestSurfacePoint(mesh, position);
    if (!(surface.distance_mm <= max_distance)) {
      std::ostringstream what;
      what << std::setprecision(3) << "is " << surface.distance_mm
           << " mm from the mesh surface (at most " << max_distance << " mm allowed)";
      throw BadInput(f.where() + ": field 'position_mm'", what.str(),
                     "place the marker on the skin of the mesh it is loaded with");
    }
    marker.triangle = surface.triangle;
    marker.barycentric = surface.barycentric;
    layout.markers.push_back(marker);
  }
  CheckLayout(layout, mesh, name);
}

void WriteFaceRig(const FaceModel& model, const std::filesystem::path& path) {
  const MuscleRig& rig = model.muscles;
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << std::setprecision(17);
    out << "%YAML:1.0\n---\n";
    out << "max_marker_distance_mm: " << kDefaultMaxMarkerDistanceMm << "\n";
    out << "muscles:\n";
    for (const LinearMuscle& m : rig.muscles) {
      out << "  - { name: " << m.name << ", attachment_mm: ";
      WriteVector3(out, m.attachment_mm);
      out << ", insertion_mm: ";
      WriteVector3(out, m.insertion_mm);
      out << ", zone_angle_rad: " << m.zone_angle_rad
          << ", falloff_start_mm: " << m.falloff_start_mm
          << ", falloff_end_mm: " << m.falloff_end_mm << ", strength_mm: " << m.strength_mm
          << " }\n";
    }
    const Jaw& jaw = rig.jaw;
    out << "jaw: { hinge_mm: ";
    WriteVector3(out, jaw.hinge_mm);
    out << ", axis: ";
    WriteVector3(out, jaw.axis);
    out << ", max_angle_rad: " << jaw.max_angle_rad << ", lip_line_y_mm: " << jaw.lip_line_y_mm
        << ", mouth_half_width_mm: " << jaw.mouth_half_width_mm
        << ", inner_blend_mm: " << jaw.inner_blend_mm << ", outer_blend_mm: " << jaw.outer_blend_mm
        << ", back_fade_start_mm: " << jaw.back_fade_start_mm
        << ", back_fade_end_mm: " << jaw.back_fade_end_mm << " }\n";
    out << "eyelids:\n";
    for (const Eyelid* lid : {&rig.eyelid_left, &rig.eyelid_right}) {
      out << "  - { name: " << lid->name << ", center_mm: ";
      WriteVector3(out, lid->center_mm);
      out << ", half_width_mm: " << lid->half_width_mm
          << ", upper_margin_rad: " << lid->upper_margin_rad
          << ", lower_margin_rad: " << lid->lower_margin_rad << ", upper_meet: " << lid->upper_meet
          << ", lower_meet: " << lid->lower_meet << ", upper_reach_rad: " << lid->upper_reach_rad
          << ", lower_reach_rad: " << lid->lower_reach_rad
          << ", fade_start_mm: " << lid->fade_start_mm << ", fade_end_mm: " << lid->fade_end_mm
          << " }\n";
    }
    out << "markers:\n";
    for (const Marker& m : model.layout.markers) {
      out << "  - { name: " << m.name << ", group: " << m.group << ", role: " << m.role
          << ", diameter_mm: " << m.diameter_mm << ", position_mm: ";
      WriteVector3(out, MarkerPosition(model.neutral_mesh, model.neutral_mesh.vertices, m));
      out << " }\n";
    }
  });
}

}  // namespace facecap
