#include "facecap/io/viewer_page.h"

#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "facecap/io/base64.h"
#include "facecap/io/page_template.h"
#include "facecap/io/web_assets.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

std::string ReadBinary(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw BadInput(path.string(), "cannot be read", "write face.glb first");
  std::stringstream bytes;
  bytes << stream.rdbuf();
  return bytes.str();
}

// Marker positions as little-endian float32 (NaN where missing), frame-major, base64.
std::string PackPositions(const MarkerTrajectories& markers) {
  std::string bytes;
  bytes.reserve(markers.frame_count() * markers.marker_count() * 3 * sizeof(float));
  for (const std::vector<MarkerSample>& row : markers.samples) {
    for (const MarkerSample& sample : row) {
      for (int k = 0; k < 3; ++k) {
        const float value = sample.valid ? static_cast<float>(sample.position_mm[k])
                                         : std::numeric_limits<float>::quiet_NaN();
        bytes.append(reinterpret_cast<const char*>(&value), sizeof(float));
      }
    }
  }
  return Base64Encode(bytes);
}

}  // namespace

void WriteViewerPage(const ViewerPageInput& input, const std::filesystem::path& path) {
  if (input.rig == nullptr || input.markers == nullptr) {
    throw Failure(path.string(), "the viewer needs the rig and the markers");
  }
  nlohmann::json data;
  data["frames"] = input.markers->frame_count();
  data["fps"] = input.markers->rate_hz;
  data["glb"] = Base64Encode(ReadBinary(input.face_glb));
  nlohmann::json cameras = nlohmann::json::array();
  for (const Camera& camera : input.rig->cameras) {
    std::vector<double> rotation;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) rotation.push_back(camera.cam_from_rig.rotation(r, c));
    }
    const Eigen::Vector3d& t = camera.cam_from_rig.translation;
    cameras.push_back({{"name", camera.name},
                       {"width", camera.image_width},
                       {"height", camera.image_height},
                       {"fx", camera.fx},
                       {"fy", camera.fy},
                       {"cx", camera.cx},
                       {"cy", camera.cy},
                       {"R", rotation},
                       {"t", {t.x(), t.y(), t.z()}}});
  }
  data["cameras"] = cameras;
  std::vector<int> status;
  for (const std::vector<MarkerSample>& row : input.markers->samples) {
    for (const MarkerSample& sample : row) status.push_back(static_cast<int>(sample.status));
  }
  data["markers"] = {{"labels", input.markers->labels},
                     {"positions", PackPositions(*input.markers)},
                     {"status", status}};

  const std::string data_text = JsonForScript(data);
  const std::string page = FillPageTemplate(
      web_assets::kViewerHtml,
      {{"@SCRIPT@", web_assets::kViewerScript}, {"@TITLE@", input.title}, {"@DATA@", data_text}});
  WriteFileAtomically(path, [&](std::ostream& out) { out << page; });
}

}  // namespace facecap
