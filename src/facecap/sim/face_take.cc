#include "facecap/sim/face_take.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "facecap/camera/rig_io.h"
#include "facecap/face/eye_status.h"
#include "facecap/io/csv.h"
#include "facecap/io/frame_sink.h"
#include "facecap/sim/marker_visibility.h"
#include "facecap/sim/random.h"
#include "facecap/sim/test_scene.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"
#include "facecap/util/progress.h"

namespace facecap {
namespace fs = std::filesystem;

namespace {

constexpr float kSkinAlbedo = 0.55f;
// Retro-reflective markers lit by a ring light at each lens, as optical capture rigs use them
// (see RenderDisc::retro_dn): well above the brightest lit skin (white_dn x 0.55 ~ 130 DN).
constexpr float kMarkerRetroDn = 200.0f;
constexpr float kHairAlbedo = 0.12f;
constexpr float kTeethAlbedo = 0.95f;
constexpr float kCavityAlbedo = 0.04f;
constexpr float kOccluderAlbedo = 0.05f;
constexpr int kOccluderFrames = 12;  // Within the 5-20 frames of issue 4.
// Teeth in camera 0 count as visible (events.csv) from this many square pixels of them seen lit.
constexpr double kTeethVisibleAreaPx = 12;
constexpr int kDarkCameraFrames = 10;
// Motion blur is drawn as passes spread over the exposure; a marker's image may move at most
// this far between two passes (px), so that a fast turn smears it as a real exposure does
// instead of printing overlapping copies of it (a 328 deg/s turn over the stress preset's 20 ms
// moves a cheek marker some 13 px: its five passes drew a staircase of five copies).
constexpr double kMaxBlurStepPx = 1.0;
constexpr int kMaxPasses = 41;

// The passes frame `t` needs (odd, at least `minimum`): the head's motion over the exposure
// moves no marker's image more than kMaxBlurStepPx between two passes, in any camera.
int PassesForMotion(const Rig& rig, const Performance& performance,
                    const std::vector<Eigen::Vector3d>& markers_in_face, double t,
                    double exposure_s, int minimum) {
  if (exposure_s <= 0) return minimum;
  const Rigid3 opening = performance.RigFromFaceAt(t - 0.5 * exposure_s);
  const Rigid3 closing = performance.RigFromFaceAt(t + 0.5 * exposure_s);
  double travel_px = 0;
  for (const Camera& camera : rig.cameras) {
    for (const Eigen::Vector3d& marker : markers_in_face) {
      const std::optional<Eigen::Vector2d> a = camera.Project(opening * marker);
      const std::optional<Eigen::Vector2d> b = camera.Project(closing * marker);
      if (a && b) travel_px = std::max(travel_px, (*a - *b).norm());
    }
  }
  int passes = std::max(minimum, static_cast<int>(std::ceil(travel_px / kMaxBlurStepPx)) + 1);
  if (passes % 2 == 0) ++passes;
  return std::min(passes, kMaxPasses);
}

// Van der Corput radical inverse: well spread sub-pixel offsets for any number of passes.
float RadicalInverse(int index, int base) {
  float result = 0, scale = 1.0f / base;
  for (int i = index; i > 0; i /= base, scale /= base) result += scale * (i % base);
  return result;
}

Eigen::Vector3f ToFloat(const Eigen::Vector3d& v) { return v.cast<float>(); }

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// Square pixels of `mesh` (rig frame) the rasteriser's last pass shows: the projected area of
// the triangles whose corners all lie on the drawn surface (1 mm of depth tolerance).
double SeenAreaPx(const Rasterizer& rasterizer, const RenderMesh& mesh) {
  const Camera& camera = rasterizer.camera();
  std::vector<Eigen::Vector2d> pixels(mesh.positions_in_rig.size());
  std::vector<bool> seen(mesh.positions_in_rig.size(), false);
  for (size_t v = 0; v < mesh.positions_in_rig.size(); ++v) {
    const Eigen::Vector3d point_in_cam =
        camera.cam_from_rig * mesh.positions_in_rig[v].cast<double>();
    if (point_in_cam.z() <= 0) continue;
    pixels[v] = camera.ProjectFromCam(point_in_cam);
    const int x = static_cast<int>(std::lround(pixels[v].x()));
    const int y = static_cast<int>(std::lround(pixels[v].y()));
    if (x < 0 || y < 0 || x >= camera.image_width || y >= camera.image_height) continue;
    const float inverse_depth = rasterizer.InverseDepthAt(x, y);
    seen[v] = inverse_depth > 0 && 1.0 / inverse_depth > point_in_cam.z() - 1.0;
  }
  double area = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!seen[t[0]] || !seen[t[1]] || !seen[t[2]]) continue;
    const Eigen::Vector2d a = pixels[t[1]] - pixels[t[0]], b = pixels[t[2]] - pixels[t[0]];
    area += 0.5 * std::abs(a.x() * b.y() - a.y() * b.x());
  }
  return area;
}

// A rectangle mesh in the face frame facing +z (out of the face).
RenderMesh FaceFrameRectangle(const Eigen::Vector3d& centre, double half_x, double half_y,
                              int cells, float albedo, float gloss) {
  RenderMesh mesh = MakeRectangleMesh(ToFloat(centre), {static_cast<float>(half_x), 0, 0},
                                      {0, static_cast<float>(half_y), 0}, cells, albedo);
  mesh.gloss.assign(mesh.positions_in_rig.size(), gloss);
  return mesh;
}

// A row of teeth in the face frame: a strip from y_edge (the biting edge) to y_root, bent into
// an arch whose front follows z = front_z - curvature x^2 for |x| <= half_width, facing out.
RenderMesh DentalArch(double half_width, double y_edge, double y_root, double front_z,
                      double curvature) {
  constexpr int kColumns = 16, kRows = 4;
  RenderMesh mesh;
  for (int i = 0; i <= kRows; ++i) {
    for (int j = 0; j <= kColumns; ++j) {
      const double x = half_width * (2.0 * j / kColumns - 1);
      const double y = y_edge + (y_root - y_edge) * i / kRows;
      mesh.positions_in_rig.push_back(ToFloat({x, y, front_z - curvature * x * x}));
      mesh.normals_in_rig.push_back(ToFloat(Eigen::Vector3d(2 * curvature * x, 0, 1).normalized()));
      mesh.albedo.push_back(kTeethAlbedo);
      mesh.gloss.push_back(0.6f);
    }
  }
  const bool edge_below = y_edge < y_root;  // Counter-clockwise seen from the front.
  for (int i = 0; i < kRows; ++i) {
    for (int j = 0; j < kColumns; ++j) {
      const int a = i * (kColumns + 1) + j, b = a + 1, c = a + kColumns + 1, d = c + 1;
      if (edge_below) {
        mesh.triangles.emplace_back(a, b, d);
        mesh.triangles.emplace_back(a, d, c);
      } else {
        mesh.triangles.emplace_back(a, d, b);
        mesh.triangles.emplace_back(a, c, d);
      }
    }
  }
  return mesh;
}

// Paper section 5.2 by face/eye_status.h, so that truth and result spell the status alike.
std::string EyeStatusOf(double ratio) {
  if (std::isnan(ratio)) return "unknown";
  return std::string(EyeStateName(ClassifyEye(1.0, ratio).state));
}

}  // namespace

FaceTakeOptions FaceTakeOptions::Stress() {
  FaceTakeOptions options;
  options.stress = true;
  options.passes = 5;
  options.exposure_s = 0.02;
  options.sensor.read_noise_dn = 3.0;
  options.sensor.shot_noise_dn2_per_dn = 0.1;
  options.sensor.defocus_sigma_px = 1.0;
  return options;
}

void FaceTakeOptions::Check() const {
  if (!(fps > 0 && fps <= 1000)) throw BadInput("--fps", "must be in (0, 1000]");
  if (frames < 1) throw BadInput("--frames", "must be at least 1");
  // Odd: the middle pass lies at the frame time, unjittered, and gives the truth visibility.
  if (passes < 1 || passes > 63 || passes % 2 == 0) {
    throw BadInput("passes", "must be odd and in [1, 63]");
  }
  if (!(exposure_s >= 0 && exposure_s <= 1 / fps)) {
    throw BadInput("exposure_s", "must be in [0, 1/fps]");
  }
  sensor.Check();
}

struct FaceTakeRenderer::State {
  const Rig& rig;
  const Performer& performer;
  FaceTakeOptions options;
  Performance performance;
  std::vector<Rasterizer> rasterizers;
  std::vector<Sensor> sensors;
  SimRandom random;

  RenderMesh face;  // Triangles, albedo, gloss, discs; positions filled per pass.
  std::vector<RenderDisc> discs;
  std::vector<RenderMesh> props_in_face;  // Cavity, teeth: face-frame geometry.
  std::vector<RenderMesh> props;          // The same, in the rig frame per pass.
  std::vector<bool> prop_is_lower_teeth;
  std::vector<bool> prop_is_teeth;
  RenderMesh occluder_in_face, occluder;
  // Lip markers: their gap beyond the neutral one says how much light enters the mouth.
  std::vector<int> upper_lip_markers, lower_lip_markers;
  double neutral_lip_gap_mm = 0;
  // Frames where camera 0 sees the teeth lit (for events.csv), with the largest area seen.
  std::vector<std::pair<int, double>> teeth_seen_area_px;
  std::map<int, PerformerShape> shapes;
  PerformerShape neutral;
  int occluder_start = -1, dark_start = -1, dark_camera = -1;
  std::array<std::array<int, 2>, 2> lids{{{-1, -1}, {-1, -1}}};  // [eye][upper, lower]
  std::array<double, 2> neutral_lid_distance{{0, 0}};

  State(const Rig& rig_in, const Performer& performer_in, const FaceTakeOptions& options_in)
      : rig(rig_in),
        performer(performer_in),
        options(options_in),
        performance(performer_in, MakePerformanceOptions(options_in)),
        random(options_in.seed) {}

  static PerformanceOptions MakePerformanceOptions(const FaceTakeOptions& options) {
    PerformanceOptions performance;
    performance.fps = options.fps;
    performance.frames = options.frames;
    performance.stress = options.stress;
    performance.target_in_rig = options.target_in_rig;
    return performance;
  }

  const PerformerShape& Shape(int frame) {
    auto found = shapes.find(frame);
    if (found != shapes.end()) return found->second;
    while (!shapes.empty() && shapes.begin()->first < frame - 2) shapes.erase(shapes.begin());
    return shapes.emplace(frame, performer.Deform(performance.ContractionsAt(frame / options.fps)))
        .first->second;
  }
};

FaceTakeRenderer::FaceTakeRenderer(const Rig& rig, const Performer& performer,
                                   const FaceTakeOptions& options)
    : state_(std::make_unique<State>(rig, performer, options)) {
  options.Check();
  State& s = *state_;
  for (const Camera& camera : rig.cameras) {
    s.rasterizers.emplace_back(camera);
    s.sensors.emplace_back(camera, options.sensor);
  }
  s.neutral = performer.Deform(performer.Expression("neutral"));
  const std::vector<PerformerMarker>& markers = performer.markers();

  // Skin with a faint mottling (a perfectly uniform albedo looks like plastic), eyebrows and
  // hair in the stress preset, specular skin there too.
  RenderMesh& face = s.face;
  face.triangles = performer.triangles();
  const size_t vertex_count = s.neutral.vertices.size();
  face.positions_in_rig.resize(vertex_count);
  face.normals_in_rig.resize(vertex_count);
  face.albedo.resize(vertex_count);
  face.gloss.assign(vertex_count, options.stress ? 0.25f : 0.0f);
  double hairline = -1e9;
  for (const Eigen::Vector3d& marker : s.neutral.marker_positions)
    hairline = std::max(hairline, marker.y());
  hairline += 12;
  std::map<std::string, std::vector<Eigen::Vector3d>> brows;
  for (size_t m = 0; m < markers.size(); ++m) {
    if (markers[m].group.rfind("brow", 0) == 0)
      brows[markers[m].group].push_back(s.neutral.marker_positions[m]);
  }
  for (size_t v = 0; v < vertex_count; ++v) {
    const Eigen::Vector3d& p = s.neutral.vertices[v];
    float albedo =
        kSkinAlbedo * static_cast<float>(1 + 0.04 * std::sin(p.x() / 9) * std::sin(p.y() / 11) +
                                         0.03 * std::sin(p.z() / 7 + p.x() / 13));
    if (options.stress) {
      bool hair = p.y() > hairline || (p.z() < -30 && p.y() > -20);
      for (auto& [group, points] : brows) {
        // A brow: a band 4 mm either side of the line through its markers, raised 3 mm.
        std::sort(points.begin(), points.end(),
                  [](const auto& a, const auto& b) { return a.x() < b.x(); });
        for (size_t i = 0; i + 1 < points.size(); ++i) {
          const Eigen::Vector3d a = points[i] + Eigen::Vector3d(0, 3, 0),
                                b = points[i + 1] + Eigen::Vector3d(0, 3, 0);
          const double u = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), -0.2, 1.2);
          if ((p - (a + u * (b - a))).norm() < 4) hair = true;
        }
      }
      if (hair) {
        albedo = kHairAlbedo;
        face.gloss[v] = 0.05f;
      }
    }
    face.albedo[v] = albedo;
  }
  s.discs.resize(markers.size());
  for (size_t m = 0; m < markers.size(); ++m) {
    s.discs[m].radius_mm = static_cast<float>(markers[m].diameter_mm / 2);
    s.discs[m].retro_dn = kMarkerRetroDn;
    s.discs[m].centre_in_rig = ToFloat(s.neutral.marker_positions[m]);
    s.discs[m].normal_in_rig = ToFloat(s.neutral.marker_normals[m]);
  }
  {
    RenderMesh neutral_mesh = face;
    for (size_t v = 0; v < vertex_count; ++v)
      neutral_mesh.positions_in_rig[v] = ToFloat(s.neutral.vertices[v]);
    // 2 mm: the skin slides a little under a marker's disc as the face moves.
    AssignDiscsToTriangles(s.discs, 2.0f, neutral_mesh);
    face.disc_begin = std::move(neutral_mesh.disc_begin);
    face.disc_index = std::move(neutral_mesh.disc_index);
  }

  // The mouth: a dark cavity behind the lips, and in the stress preset the teeth in front of
  // it, bright blobs that are not markers when the mouth opens. Placed from the mouth markers:
  // the lip slit halfway between the upper and lower lip markers, the lips' front a parabola
  // through the upper lip markers and the corners. The upper teeth sit on the skull, their edge
  // 3.5 mm below the slit (some 4 mm below the upper lip's edge, as upper incisors show in
  // speech); the lower teeth 1.5 mm behind them with their edge 1.5 mm above the slit (2 mm above
  // the lower lip's edge; an overbite of 5 mm), carried by the jaw. The upper teeth's front lies
  // 6.5 mm behind the lip markers' parabola, inside the lips, so that closed lips hide them.
  std::vector<int> mouth, corners;
  for (size_t m = 0; m < markers.size(); ++m) {
    if (markers[m].group != "mouth") continue;
    mouth.push_back(static_cast<int>(m));
    if (markers[m].role.rfind("upper", 0) == 0) s.upper_lip_markers.push_back(static_cast<int>(m));
    if (markers[m].role.rfind("lower", 0) == 0) s.lower_lip_markers.push_back(static_cast<int>(m));
    if (markers[m].role.rfind("corner", 0) == 0) corners.push_back(static_cast<int>(m));
  }
  auto mean_of = [&](const std::vector<int>& indices, const std::vector<Eigen::Vector3d>& points) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int m : indices) sum += points[m];
    return Eigen::Vector3d(sum / static_cast<double>(indices.size()));
  };
  if (!mouth.empty()) {
    const Eigen::Vector3d centre = mean_of(mouth, s.neutral.marker_positions);
    double half_width = 0;
    for (int m : mouth)
      half_width = std::max(half_width, std::abs(s.neutral.marker_positions[m].x() - centre.x()));
    s.props_in_face.push_back(FaceFrameRectangle(centre + Eigen::Vector3d(0, 0, -14),
                                                 0.8 * half_width, 14, 6, kCavityAlbedo, 0));
    s.prop_is_lower_teeth.push_back(false);
    s.prop_is_teeth.push_back(false);
  }
  if (!s.upper_lip_markers.empty() && !s.lower_lip_markers.empty()) {
    const Eigen::Vector3d upper = mean_of(s.upper_lip_markers, s.neutral.marker_positions);
    const Eigen::Vector3d lower = mean_of(s.lower_lip_markers, s.neutral.marker_positions);
    s.neutral_lip_gap_mm = (upper - lower).norm();
    if (options.stress && !corners.empty()) {
      const Eigen::Vector3d corner = mean_of(corners, s.neutral.marker_positions);
      double upper_x = 0, corner_x = 0;
      for (int m : s.upper_lip_markers) upper_x += std::abs(s.neutral.marker_positions[m].x());
      for (int m : corners) corner_x += std::abs(s.neutral.marker_positions[m].x());
      upper_x /= static_cast<double>(s.upper_lip_markers.size());
      corner_x /= static_cast<double>(corners.size());
      const double curvature =
          std::max(0.0, (upper.z() - corner.z()) / (corner_x * corner_x - upper_x * upper_x));
      const double lips_front_z = upper.z() + curvature * upper_x * upper_x;
      const double slit_y = 0.5 * (upper.y() + lower.y());
      const double teeth_half_width = 0.6 * corner_x;
      s.props_in_face.push_back(
          DentalArch(teeth_half_width, slit_y - 3.5, slit_y + 5, lips_front_z - 6.5, curvature));
      s.prop_is_lower_teeth.push_back(false);
      s.prop_is_teeth.push_back(true);
      s.props_in_face.push_back(DentalArch(0.9 * teeth_half_width, slit_y + 1.5, slit_y - 6,
                                           lips_front_z - 8, curvature));
      s.prop_is_lower_teeth.push_back(true);
      s.prop_is_teeth.push_back(true);
    }
  }
  // A marker on the lip's edge overhangs the slit, and more so as the mouth opens: the part of
  // its disc over the slit is seen in front of the cavity or the teeth, so the props carry the
  // discs as the skin does, and the visibility truth counts that part as seen. 30 mm: the
  // cavity lies 14 mm behind the lips and the lower lip travels with the jaw.
  for (RenderMesh& prop : s.props_in_face) AssignDiscsToTriangles(s.discs, 30.0f, prop);
  s.props = s.props_in_face;

  // Eyes: the lid markers and their neutral distance (paper section 5.2).
  for (size_t m = 0; m < markers.size(); ++m) {
    const int eye = markers[m].group == "eye_left" ? 0 : markers[m].group == "eye_right" ? 1 : -1;
    if (eye < 0) continue;
    if (markers[m].role == "upper_lid") s.lids[eye][0] = static_cast<int>(m);
    if (markers[m].role == "lower_lid") s.lids[eye][1] = static_cast<int>(m);
  }
  for (int eye = 0; eye < 2; ++eye) {
    if (s.lids[eye][0] >= 0 && s.lids[eye][1] >= 0) {
      s.neutral_lid_distance[eye] =
          (s.neutral.marker_positions[s.lids[eye][0]] - s.neutral.marker_positions[s.lids[eye][1]])
              .norm();
    }
  }

  // Stress props: a dark occluder (a hand passing) over the left cheek, one camera dark.
  const int neutral_frames = 15;
  if (options.stress && options.frames >= neutral_frames + kOccluderFrames + 2) {
    s.occluder_start = std::max(neutral_frames + 1, static_cast<int>(options.frames * 0.3));
    s.occluder_start = std::min(s.occluder_start, options.frames - kOccluderFrames);
    s.occluder_in_face = FaceFrameRectangle({0, 0, 0}, 28, 20, 4, kOccluderAlbedo, 0);
    s.occluder = s.occluder_in_face;
  }
  if (options.stress && options.frames >= neutral_frames + kDarkCameraFrames + 2) {
    s.dark_camera = std::min(1, rig.size() - 1);
    s.dark_start = std::max(neutral_frames + 1, static_cast<int>(options.frames * 0.55));
    s.dark_start = std::min(s.dark_start, options.frames - kDarkCameraFrames);
  }
}

FaceTakeRenderer::~FaceTakeRenderer() = default;

const Performance& FaceTakeRenderer::performance() const { return state_->performance; }

std::vector<PerformanceEvent> FaceTakeRenderer::Events() const {
  const State& s = *state_;
  std::vector<PerformanceEvent> events = s.performance.events();
  if (s.occluder_start >= 0) {
    events.push_back({s.occluder_start, "occlusion",
                      "dark occluder in front of the left cheek for " +
                          std::to_string(kOccluderFrames) + " frames (to frame " +
                          std::to_string(s.occluder_start + kOccluderFrames - 1) + ")"});
  }
  if (s.dark_start >= 0) {
    events.push_back({s.dark_start, "dark_camera",
                      "camera " + std::to_string(s.dark_camera) + " black for " +
                          std::to_string(kDarkCameraFrames) + " frames (to frame " +
                          std::to_string(s.dark_start + kDarkCameraFrames - 1) + ")"});
  }
  // Spans of consecutive frames in which camera 0 saw the teeth lit.
  const auto& seen = s.teeth_seen_area_px;
  for (size_t begin = 0, end; begin < seen.size(); begin = end) {
    double largest_px = seen[begin].second;
    for (end = begin + 1; end < seen.size() && seen[end].first == seen[end - 1].first + 1; ++end)
      largest_px = std::max(largest_px, seen[end].second);
    char detail[128];
    std::snprintf(detail, sizeof(detail),
                  "teeth seen by camera 0 for %d frames (to frame %d), up to %.0f px",
                  static_cast<int>(end - begin), seen[end - 1].first, largest_px);
    events.push_back({seen[begin].first, "teeth", detail});
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const auto& a, const auto& b) { return a.frame < b.frame; });
  return events;
}

FaceTakeRenderer::FrameTruth FaceTakeRenderer::Render(int frame) {
  State& s = *state_;
  const double t = frame / s.options.fps;
  const PerformerShape& current = s.Shape(frame);
  const PerformerShape& previous = s.Shape(std::max(0, frame - 1));
  const PerformerShape& next = s.Shape(frame + 1);
  const bool occluded = s.occluder_start >= 0 && frame >= s.occluder_start &&
                        frame < s.occluder_start + kOccluderFrames;

  // The scene at time t + delta: the shape interpolated between this frame's and the
  // neighbouring frame's deformation, the head pose exact.
  std::vector<const RenderMesh*> meshes;
  float teeth_light = 0;
  auto set_scene = [&](double delta) {
    const float alpha = static_cast<float>(std::abs(delta) * s.options.fps);
    const PerformerShape& other = delta >= 0 ? next : previous;
    const Rigid3 rig_from_face = s.performance.RigFromFaceAt(t + delta);
    const Eigen::Matrix3f rotation = rig_from_face.rotation.cast<float>();
    const Eigen::Vector3f translation = rig_from_face.translation.cast<float>();
    for (size_t v = 0; v < current.vertices.size(); ++v) {
      const Eigen::Vector3f p = ToFloat(current.vertices[v]) +
                                alpha * (ToFloat(other.vertices[v]) - ToFloat(current.vertices[v]));
      const Eigen::Vector3f n =
          ToFloat(current.vertex_normals[v]) +
          alpha * (ToFloat(other.vertex_normals[v]) - ToFloat(current.vertex_normals[v]));
      s.face.positions_in_rig[v] = rotation * p + translation;
      s.face.normals_in_rig[v] = (rotation * n).normalized();
    }
    for (size_t m = 0; m < s.discs.size(); ++m) {
      const Eigen::Vector3f p =
          ToFloat(current.marker_positions[m]) +
          alpha * (ToFloat(other.marker_positions[m]) - ToFloat(current.marker_positions[m]));
      s.discs[m].centre_in_rig = rotation * p + translation;
      const Eigen::Vector3f n =
          ToFloat(current.marker_normals[m]) +
          alpha * (ToFloat(other.marker_normals[m]) - ToFloat(current.marker_normals[m]));
      s.discs[m].normal_in_rig = (rotation * n).normalized();
    }
    // The lower teeth ride on the jaw (its pose blended like the skin); the teeth are lit as far
    // as the lips part: the rasteriser casts no shadows, and between closed lips no light
    // reaches them (a gap of 1 mm lets in none, 6 mm full light).
    const Rigid3& jaw_now = current.jaw_from_neutral_jaw;
    const Rigid3& jaw_other = other.jaw_from_neutral_jaw;
    auto lip_gap_mm = [&](const PerformerShape& shape) {
      Eigen::Vector3d upper = Eigen::Vector3d::Zero(), lower = Eigen::Vector3d::Zero();
      for (int m : s.upper_lip_markers) upper += shape.marker_positions[m];
      for (int m : s.lower_lip_markers) lower += shape.marker_positions[m];
      return (upper / static_cast<double>(s.upper_lip_markers.size()) -
              lower / static_cast<double>(s.lower_lip_markers.size()))
                 .norm() -
             s.neutral_lip_gap_mm;
    };
    teeth_light = 0;
    if (!s.upper_lip_markers.empty() && !s.lower_lip_markers.empty()) {
      const double gap = lip_gap_mm(current) + alpha * (lip_gap_mm(other) - lip_gap_mm(current));
      teeth_light = static_cast<float>(SmoothStep((gap - 1) / 5));
    }
    meshes.assign(1, &s.face);
    for (size_t i = 0; i < s.props.size(); ++i) {
      RenderMesh& prop = s.props[i];
      const RenderMesh& prop_in_face = s.props_in_face[i];
      for (size_t v = 0; v < prop.positions_in_rig.size(); ++v) {
        Eigen::Vector3f p = prop_in_face.positions_in_rig[v];
        Eigen::Vector3f n = prop_in_face.normals_in_rig[v];
        if (s.prop_is_lower_teeth[i]) {
          const Eigen::Vector3d p_neutral = p.cast<double>(), n_neutral = n.cast<double>();
          const Eigen::Vector3f p_now = ToFloat(jaw_now * p_neutral);
          p = p_now + alpha * (ToFloat(jaw_other * p_neutral) - p_now);
          n = ToFloat(jaw_now.rotation * n_neutral);
        }
        prop.positions_in_rig[v] = rotation * p + translation;
        prop.normals_in_rig[v] = rotation * n;
        if (s.prop_is_teeth[i]) {
          prop.albedo[v] = kCavityAlbedo + teeth_light * (kTeethAlbedo - kCavityAlbedo);
          prop.gloss[v] = teeth_light * prop_in_face.gloss[v];
        }
      }
      meshes.push_back(&prop);
    }
    if (occluded) {
      // The occluder sweeps across the left cheek, some 50 mm in front of the skin.
      const double progress = (frame - s.occluder_start + delta * s.options.fps) / kOccluderFrames;
      const Eigen::Vector3f offset(static_cast<float>(45 - 40 * progress), -25, 125);
      for (size_t v = 0; v < s.occluder.positions_in_rig.size(); ++v) {
        s.occluder.positions_in_rig[v] =
            rotation * (s.occluder_in_face.positions_in_rig[v] + offset) + translation;
        s.occluder.normals_in_rig[v] = rotation * s.occluder_in_face.normals_in_rig[v];
      }
      meshes.push_back(&s.occluder);
    }
  };

  FrameTruth truth;
  truth.time_s = t;
  truth.rig_from_face = s.performance.RigFromFaceAt(t);
  truth.contractions = s.performance.ContractionsAt(t);
  for (size_t m = 0; m < current.marker_positions.size(); ++m) {
    truth.markers_in_rig.push_back(truth.rig_from_face * current.marker_positions[m]);
    truth.marker_normals_in_rig.push_back(truth.rig_from_face.rotation * current.marker_normals[m]);
  }

  // Passes spread symmetrically over the exposure, so that motion blur is centred on the frame
  // time the truth refers to. The middle pass (at the frame time, unjittered) goes first: the
  // truth visibility is read from its depth buffer.
  const int cameras = s.rig.size();
  truth.visible_fraction.assign(cameras, std::vector<double>(s.discs.size(), 0.0));
  truth.centre_px.assign(cameras, std::vector<Eigen::Vector2d>(s.discs.size()));
  truth.view_angle_deg.assign(cameras, std::vector<double>(s.discs.size(), 90.0));
  std::vector<bool> dark(cameras, false);
  for (int c = 0; c < cameras; ++c) {
    dark[c] = s.dark_start >= 0 && c == s.dark_camera && frame >= s.dark_start &&
              frame < s.dark_start + kDarkCameraFrames;
    s.rasterizers[c].BeginFrame();
  }
  const int passes = PassesForMotion(s.rig, s.performance, current.marker_positions, t,
                                     s.options.exposure_s, s.options.passes);
  for (int k = 0; k < passes; ++k) {
    const int p = (k + passes / 2) % passes;  // The middle pass first.
    const double delta = ((p + 0.5) / passes - 0.5) * s.options.exposure_s;
    // Sub-pixel jitter in antithetic pairs (+j, -j) after the unjittered middle pass: the passes'
    // mean offset is exactly zero, so anti-aliasing does not shift the image against the truth
    // projections (Halton points alone average to a bias of a tenth of a pixel in 3 passes).
    const int pair = (k + 1) / 2;
    const float side = k % 2 == 1 ? 0.5f : -0.5f;
    const Eigen::Vector2f jitter =
        k == 0 ? Eigen::Vector2f::Zero()
               : Eigen::Vector2f(side * RadicalInverse(pair, 2), side * RadicalInverse(pair, 3));
    set_scene(delta);
    for (int c = 0; c < cameras; ++c) {
      if (!dark[c]) {
        s.rasterizers[c].DrawPass(meshes, s.discs, s.options.lighting, jitter, 1.0f / passes);
      }
      if (k != 0) continue;
      if (c == 0 && !dark[c] && teeth_light >= 0.5f) {
        double teeth_area_px = 0;
        for (size_t i = 0; i < s.props.size(); ++i) {
          if (s.prop_is_teeth[i]) teeth_area_px += SeenAreaPx(s.rasterizers[c], s.props[i]);
        }
        if (teeth_area_px >= kTeethVisibleAreaPx)
          s.teeth_seen_area_px.emplace_back(frame, teeth_area_px);
      }
      for (size_t m = 0; m < s.discs.size(); ++m) {
        const DiscVisibility visibility =
            MeasureDiscVisibility(s.rasterizers[c], static_cast<int>(m), truth.markers_in_rig[m],
                                  truth.marker_normals_in_rig[m], s.discs[m].radius_mm);
        truth.visible_fraction[c][m] = dark[c] ? 0.0 : visibility.visible_fraction;
        truth.centre_px[c][m] = visibility.centre_px;
        truth.view_angle_deg[c][m] = visibility.view_angle_deg;
      }
    }
  }
  for (int c = 0; c < cameras; ++c) {
    SimRandom noise = s.random.Fork(static_cast<uint64_t>(frame) * cameras + c);
    const cv::Mat radiance = dark[c] ? cv::Mat::zeros(s.rasterizers[c].radiance().size(), CV_32FC1)
                                     : s.rasterizers[c].radiance();
    truth.images.push_back(s.sensors[c].Expose(radiance, noise));
  }
  return truth;
}

void WriteFaceTake(const Rig& rig, const Performer& performer, const FaceTakeOptions& options,
                   const LayoutWriter& write_layout, const fs::path& out) {
  options.Check();
  ValidateRig(rig, "simulated rig");
  EnsureWritableDirectory(out);
  EnsureWritableDirectory(out / "truth");
  FaceTakeRenderer renderer(rig, performer, options);
  const std::vector<PerformerMarker>& markers = performer.markers();

  std::vector<std::unique_ptr<FrameSink>> sinks;
  for (int c = 0; c < rig.size(); ++c) {
    const Camera& camera = rig.cameras[c];
    sinks.push_back(OpenTakeFrameSink(out, c, options.format,
                                      {camera.image_width, camera.image_height}, options.fps));
  }
  const fs::path truth_dir = out / "truth";
  CsvWriter markers_csv(truth_dir / "markers.csv",
                        {"frame", "time_s", "marker", "x_mm", "y_mm", "z_mm"});
  CsvWriter visibility_csv(truth_dir / "visibility.csv",
                           {"frame", "camera", "marker", "visible", "visible_fraction", "u_px",
                            "v_px", "view_angle_deg"});
  CsvWriter head_csv(truth_dir / "head_pose.csv",
                     {"frame", "time_s", "rx", "ry", "rz", "tx_mm", "ty_mm", "tz_mm"});
  std::vector<std::string> muscle_header = {"frame", "time_s"};
  for (const std::string& name : performer.contraction_names()) muscle_header.push_back(name);
  CsvWriter muscles_csv(truth_dir / "muscles.csv", muscle_header);
  CsvWriter eyes_csv(truth_dir / "eyes.csv", {"frame", "time_s", "left_status", "right_status",
                                              "left_ratio", "right_ratio"});

  std::array<std::array<int, 2>, 2> lids{{{-1, -1}, {-1, -1}}};
  for (size_t m = 0; m < markers.size(); ++m) {
    const int eye = markers[m].group == "eye_left" ? 0 : markers[m].group == "eye_right" ? 1 : -1;
    if (eye >= 0 && markers[m].role == "upper_lid") lids[eye][0] = static_cast<int>(m);
    if (eye >= 0 && markers[m].role == "lower_lid") lids[eye][1] = static_cast<int>(m);
  }
  std::array<double, 2> neutral_distance{{std::nan(""), std::nan("")}};

  std::unique_ptr<ProgressBar> progress;
  if (options.show_progress)
    progress = std::make_unique<ProgressBar>("simulate", options.frames, "frame-sets");
  for (int frame = 0; frame < options.frames; ++frame) {
    const FaceTakeRenderer::FrameTruth truth = renderer.Render(frame);
    for (int c = 0; c < rig.size(); ++c) sinks[c]->Write(truth.images[c]);
    for (size_t m = 0; m < markers.size(); ++m) {
      const Eigen::Vector3d& p = truth.markers_in_rig[m];
      markers_csv.AddRow({frame, truth.time_s, markers[m].name, p.x(), p.y(), p.z()});
    }
    for (int c = 0; c < rig.size(); ++c) {
      for (size_t m = 0; m < markers.size(); ++m) {
        const double fraction = truth.visible_fraction[c][m];
        visibility_csv.AddRow(
            {frame, c, markers[m].name, IsVisible(fraction, truth.view_angle_deg[c][m]), fraction,
             truth.centre_px[c][m].x(), truth.centre_px[c][m].y(), truth.view_angle_deg[c][m]});
      }
    }
    const Eigen::Vector3d rotation = truth.rig_from_face.RotationVector();
    const Eigen::Vector3d& translation = truth.rig_from_face.translation;
    head_csv.AddRow({frame, truth.time_s, rotation.x(), rotation.y(), rotation.z(), translation.x(),
                     translation.y(), translation.z()});
    std::vector<CsvField> muscle_row = {frame, truth.time_s};
    for (int i = 0; i < truth.contractions.size(); ++i)
      muscle_row.emplace_back(truth.contractions[i]);
    muscles_csv.AddRow(muscle_row);
    std::array<double, 2> ratio{{std::nan(""), std::nan("")}};
    for (int eye = 0; eye < 2; ++eye) {
      if (lids[eye][0] < 0 || lids[eye][1] < 0) continue;
      const double distance =
          (truth.markers_in_rig[lids[eye][0]] - truth.markers_in_rig[lids[eye][1]]).norm();
      if (frame == 0) neutral_distance[eye] = distance;  // Frame 0 is the neutral face.
      ratio[eye] = distance / neutral_distance[eye];
    }
    eyes_csv.AddRow(
        {frame, truth.time_s, EyeStatusOf(ratio[0]), EyeStatusOf(ratio[1]), ratio[0], ratio[1]});
    if (progress) progress->Update(frame + 1);
  }
  if (progress) progress->Finish();
  CsvWriter events_csv(truth_dir / "events.csv", {"frame", "event", "detail"});
  for (const PerformanceEvent& event : renderer.Events()) {
    if (event.frame < options.frames) events_csv.AddRow({event.frame, event.event, event.detail});
  }
  for (auto& sink : sinks) sink->Close();
  markers_csv.Close();
  visibility_csv.Close();
  head_csv.Close();
  muscles_csv.Close();
  eyes_csv.Close();
  events_csv.Close();
  WriteRig(rig, truth_dir / "rig.yaml");
  WriteRig(rig, out / "rig.yaml");
  if (write_layout) write_layout(out / "layout.yaml");
}

}  // namespace facecap
