#include "facecap/camera/rig.h"

#include <cmath>
#include <numbers>
#include <set>

#include "facecap/geometry/rotation.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

std::string CameraWhere(const std::string& source, const Camera& camera, int index) {
  return source + ": camera " + std::to_string(index) +
         (camera.name.empty() ? "" : " '" + camera.name + "'");
}

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

}  // namespace

double Rig::BaselineMm(int i, int j) const {
  return (cameras.at(i).CenterInRig() - cameras.at(j).CenterInRig()).norm();
}

double Rig::AxisAngleDeg(int i, int j) const {
  const double cosine =
      std::clamp(cameras.at(i).OpticalAxisInRig().dot(cameras.at(j).OpticalAxisInRig()), -1.0, 1.0);
  return std::acos(cosine) * 180.0 / std::numbers::pi;
}

void ValidateRig(const Rig& rig, const std::string& source) {
  if (rig.size() < 2) {
    throw BadInput(source + ": field 'cameras'",
                   "a rig needs at least two cameras, found " + std::to_string(rig.size()),
                   "add the calibration of every camera");
  }
  std::set<std::string> names;
  for (int index = 0; index < rig.size(); ++index) {
    const Camera& camera = rig.cameras[index];
    const std::string where = CameraWhere(source, camera, index);
    auto fail = [&](const std::string& field, const std::string& what) {
      throw BadInput(where + ": field '" + field + "'", what);
    };
    if (camera.name.empty()) fail("name", "the camera has no name");
    if (!names.insert(camera.name).second) fail("name", "the name is used by an earlier camera");
    if (camera.image_width <= 0) {
      fail("image_width", "must be > 0 (got " + std::to_string(camera.image_width) + ")");
    }
    if (camera.image_height <= 0) {
      fail("image_height", "must be > 0 (got " + std::to_string(camera.image_height) + ")");
    }
    for (double value : {camera.fx, camera.fy, camera.cx, camera.cy}) {
      if (!std::isfinite(value)) fail("K", "holds a number that is not finite");
    }
    if (camera.fx <= 0) fail("K", "fx must be > 0 (got " + Number(camera.fx) + ")");
    if (camera.fy <= 0) fail("K", "fy must be > 0 (got " + Number(camera.fy) + ")");
    if (camera.cx < 0 || camera.cx > camera.image_width || camera.cy < 0 ||
        camera.cy > camera.image_height) {
      fail("K", "the principal point (" + Number(camera.cx) + ", " + Number(camera.cy) +
                    ") is outside the " + std::to_string(camera.image_width) + "x" +
                    std::to_string(camera.image_height) + " image");
    }
    for (double value : camera.distortion.ToArray()) {
      if (!std::isfinite(value)) fail("dist", "holds a number that is not finite");
    }
    const Eigen::Matrix3d rotation = camera.cam_from_rig.RotationMatrix();
    if (!rotation.allFinite()) {
      fail("R", "holds a number that is not finite");
    }
    if (!IsRotationMatrix(rotation)) {
      fail("R", "is not a rotation (must be orthonormal with det +1 to 1e-6)");
    }
    if (!camera.cam_from_rig.translation.allFinite()) {
      fail("t", "holds a number that is not finite");
    }
  }
}

}  // namespace facecap
