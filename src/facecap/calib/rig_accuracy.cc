#include "facecap/calib/rig_accuracy.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include "facecap/geometry/rotation.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// Pixels of a 17 x 13 grid over the whole image, the image corners included: the corners are
// where distortion is strongest and an ill-fitted model strays farthest.
std::vector<Eigen::Vector2d> ImageGrid(const Camera& camera) {
  std::vector<Eigen::Vector2d> pixels;
  for (int row = 0; row <= 12; ++row) {
    for (int col = 0; col <= 16; ++col) {
      pixels.emplace_back(col * (camera.image_width - 1) / 16.0,
                          row * (camera.image_height - 1) / 12.0);
    }
  }
  return pixels;
}

// Largest distance between a grid pixel and its truth ray's point at `depth_mm`, projected by
// the estimate: through estimate_from_truth_rig and the estimated pose when given, else in the
// camera's own frame.
double ModelDifferencePx(const Camera& truth, const Camera& estimate, double depth_mm,
                         const Rigid3* estimate_from_truth_rig) {
  double worst = 0;
  for (const Eigen::Vector2d& pixel : ImageGrid(truth)) {
    const Eigen::Vector3d ray_in_cam = truth.PixelToRayInCam(pixel);
    const Eigen::Vector3d point_in_truth_cam = ray_in_cam * (depth_mm / ray_in_cam.z());
    Eigen::Vector2d projected;
    if (estimate_from_truth_rig == nullptr) {
      projected = estimate.ProjectFromCam(point_in_truth_cam);
    } else {
      const Eigen::Vector3d point_in_estimate_rig =
          *estimate_from_truth_rig * (truth.cam_from_rig.Inverse() * point_in_truth_cam);
      const std::optional<Eigen::Vector2d> pixel_by_estimate =
          estimate.Project(point_in_estimate_rig);
      // Behind the estimated camera: the estimate is no model of this camera at all.
      if (!pixel_by_estimate) return std::numeric_limits<double>::infinity();
      projected = *pixel_by_estimate;
    }
    worst = std::max(worst, (projected - pixel).norm());
  }
  return worst;
}

Rigid3 EstimateFromTruthRig(const Rig& truth, const Rig& estimate) {
  Eigen::Matrix3d correlation = Eigen::Matrix3d::Zero();
  for (int c = 0; c < truth.size(); ++c) {
    for (const Eigen::Vector2d& pixel : ImageGrid(truth.cameras[c])) {
      correlation += estimate.cameras[c].PixelToRayInRig(pixel) *
                     truth.cameras[c].PixelToRayInRig(pixel).transpose();
    }
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(correlation,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  if (rotation.determinant() < 0) {
    Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
    flip(2, 2) = -1;
    rotation = svd.matrixU() * flip * svd.matrixV().transpose();
  }
  return Rigid3(rotation, Eigen::Vector3d::Zero());
}

void CheckSameCameras(const Rig& truth, const Rig& estimate) {
  if (truth.size() != estimate.size()) {
    throw BadInput("truth rig",
                   "has " + std::to_string(truth.size()) + " cameras but the calibrated rig has " +
                       std::to_string(estimate.size()),
                   "compare rigs of the same cameras");
  }
  for (int c = 0; c < truth.size(); ++c) {
    const Camera& t = truth.cameras[c];
    const Camera& e = estimate.cameras[c];
    if (t.name != e.name || t.image_width != e.image_width || t.image_height != e.image_height) {
      throw BadInput("truth rig: camera " + std::to_string(c) + " '" + t.name + "'",
                     "differs from the calibrated rig's camera '" + e.name + "' (" +
                         std::to_string(e.image_width) + "x" + std::to_string(e.image_height) +
                         " against " + std::to_string(t.image_width) + "x" +
                         std::to_string(t.image_height) + ")",
                     "list the same cameras in the same order");
    }
  }
}

template <typename Item, typename Field>
double MaxOf(const std::vector<Item>& items, Field field) {
  double largest = 0;
  for (const Item& item : items) largest = std::max(largest, item.*field);
  return largest;
}

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

}  // namespace

double RigAccuracy::MaxFocalErrorPercent() const {
  return MaxOf(cameras, &CameraAccuracy::focal_error_percent);
}
double RigAccuracy::MaxPrincipalPointPx() const {
  return MaxOf(cameras, &CameraAccuracy::principal_point_px);
}
double RigAccuracy::MaxModelPx() const { return MaxOf(cameras, &CameraAccuracy::model_px); }
double RigAccuracy::MaxLensPx() const { return MaxOf(cameras, &CameraAccuracy::lens_px); }
double RigAccuracy::MaxBaselineMm() const { return MaxOf(pairs, &CameraPairAccuracy::baseline_mm); }
double RigAccuracy::MaxRelativeRotationDeg() const {
  return MaxOf(pairs, &CameraPairAccuracy::relative_rotation_deg);
}

RigAccuracy MeasureRigAccuracy(const Rig& truth, const Rig& estimate, double working_distance_mm) {
  CheckSameCameras(truth, estimate);
  RigAccuracy accuracy;
  accuracy.estimate_from_truth_rig = EstimateFromTruthRig(truth, estimate);
  for (int c = 0; c < truth.size(); ++c) {
    const Camera& t = truth.cameras[c];
    const Camera& e = estimate.cameras[c];
    CameraAccuracy camera;
    camera.name = t.name;
    camera.focal_error_percent =
        100 * std::max(std::abs(e.fx - t.fx) / t.fx, std::abs(e.fy - t.fy) / t.fy);
    camera.principal_point_px = Eigen::Vector2d(e.cx - t.cx, e.cy - t.cy).norm();
    camera.model_px =
        ModelDifferencePx(t, e, working_distance_mm, &accuracy.estimate_from_truth_rig);
    camera.lens_px = ModelDifferencePx(t, e, working_distance_mm, nullptr);
    accuracy.cameras.push_back(camera);
  }
  for (int a = 0; a < truth.size(); ++a) {
    for (int b = a + 1; b < truth.size(); ++b) {
      const auto a_from_b = [](const Rig& rig, int a, int b) {
        return Eigen::Matrix3d(rig.cameras[a].cam_from_rig.rotation *
                               rig.cameras[b].cam_from_rig.rotation.transpose());
      };
      const Eigen::Matrix3d difference =
          a_from_b(estimate, a, b) * a_from_b(truth, a, b).transpose();
      CameraPairAccuracy pair;
      pair.camera_a = a;
      pair.camera_b = b;
      pair.baseline_mm = std::abs(estimate.BaselineMm(a, b) - truth.BaselineMm(a, b));
      pair.relative_rotation_deg = MatrixToRotationVector(difference).norm() * kDegPerRad;
      accuracy.pairs.push_back(pair);
    }
  }
  return accuracy;
}

nlohmann::json RigAccuracyJson(const RigAccuracy& accuracy) {
  nlohmann::json json;
  json["max"] = {{"focal_error_percent", accuracy.MaxFocalErrorPercent()},
                 {"principal_point_px", accuracy.MaxPrincipalPointPx()},
                 {"model_px", accuracy.MaxModelPx()},
                 {"lens_px", accuracy.MaxLensPx()},
                 {"baseline_mm", accuracy.MaxBaselineMm()},
                 {"relative_rotation_deg", accuracy.MaxRelativeRotationDeg()}};
  json["cameras"] = nlohmann::json::array();
  for (const CameraAccuracy& camera : accuracy.cameras) {
    json["cameras"].push_back({{"name", camera.name},
                               {"focal_error_percent", camera.focal_error_percent},
                               {"principal_point_px", camera.principal_point_px},
                               {"model_px", camera.model_px},
                               {"lens_px", camera.lens_px}});
  }
  json["pairs"] = nlohmann::json::array();
  for (const CameraPairAccuracy& pair : accuracy.pairs) {
    json["pairs"].push_back(
        {{"cameras", {accuracy.cameras[pair.camera_a].name, accuracy.cameras[pair.camera_b].name}},
         {"baseline_mm", pair.baseline_mm},
         {"relative_rotation_deg", pair.relative_rotation_deg}});
  }
  return json;
}

void PrintRigAccuracy(const RigAccuracy& accuracy, std::ostream& out) {
  out << "against truth  focal %  principal point px  model px  lens px\n";
  for (const CameraAccuracy& camera : accuracy.cameras) {
    char line[128];
    std::snprintf(line, sizeof(line), "%-13s  %7.3f  %18.2f  %8.3f  %7.3f\n", camera.name.c_str(),
                  camera.focal_error_percent, camera.principal_point_px, camera.model_px,
                  camera.lens_px);
    out << line;
  }
  for (const CameraPairAccuracy& pair : accuracy.pairs) {
    out << accuracy.cameras[pair.camera_a].name << '-' << accuracy.cameras[pair.camera_b].name
        << "  baseline error " << Format("%.3f", pair.baseline_mm) << " mm  relative rotation "
        << Format("%.4f", pair.relative_rotation_deg) << " deg\n";
  }
  out << "worst: focal " << Format("%.3f", accuracy.MaxFocalErrorPercent())
      << " %, principal point " << Format("%.2f", accuracy.MaxPrincipalPointPx()) << " px, model "
      << Format("%.3f", accuracy.MaxModelPx()) << " px, baseline "
      << Format("%.3f", accuracy.MaxBaselineMm()) << " mm, relative rotation "
      << Format("%.4f", accuracy.MaxRelativeRotationDeg()) << " deg\n";
}

}  // namespace facecap
