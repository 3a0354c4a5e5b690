#include "facecap/calib/calibration_report.h"

#include <algorithm>
#include <cstdio>

#include "facecap/util/atomic_file.h"

namespace facecap {
namespace {

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

}  // namespace

nlohmann::json CalibrationReportJson(const RigCalibration& calibration, const BoardSpec& board,
                                     const RigAccuracy* accuracy_against_truth) {
  nlohmann::json report;
  report["board"] = board.ToString();
  report["rms_px"] = calibration.rms_px;
  report["outlier_corners"] = calibration.bundle_adjustment.outlier_corners;
  report["bundle_adjustment"] = {{"iterations", calibration.bundle_adjustment.iterations},
                                 {"seconds", calibration.bundle_adjustment.seconds},
                                 {"converged", calibration.bundle_adjustment.converged},
                                 {"message", calibration.bundle_adjustment.message}};
  report["cameras"] = nlohmann::json::array();
  for (size_t c = 0; c < calibration.cameras.size(); ++c) {
    const CameraCalibrationResult& result = calibration.cameras[c];
    const Camera& camera = calibration.rig.cameras[c];
    nlohmann::json rejected = nlohmann::json::array();
    for (const RejectedView& view : result.views_rejected) {
      rejected.push_back({{"image", view.name}, {"reason", view.reason}});
    }
    nlohmann::json views = nlohmann::json::array();
    for (const ViewError& view : result.view_errors) {
      views.push_back({{"image", view.name},
                       {"corners", view.corners},
                       {"rms_px", view.rms_px},
                       {"max_px", view.max_px}});
    }
    const std::array<double, 5> dist = camera.distortion.ToArray();
    report["cameras"].push_back({{"name", result.name},
                                 {"rms_px", result.rms_px},
                                 {"views_used", result.views_used},
                                 {"views_rejected", rejected},
                                 {"views", views},
                                 {"corners_used", result.corners_used},
                                 {"outlier_corners", result.outlier_corners},
                                 {"single_camera_rms_px", result.single_camera_rms_px},
                                 {"k3_estimated", result.k3_estimated},
                                 {"k3_evidence", result.k3_evidence},
                                 {"image_width", camera.image_width},
                                 {"image_height", camera.image_height},
                                 {"fx", camera.fx},
                                 {"fy", camera.fy},
                                 {"cx", camera.cx},
                                 {"cy", camera.cy},
                                 {"dist", dist}});
  }
  report["pairs"] = nlohmann::json::array();
  for (int i = 0; i < calibration.rig.size(); ++i) {
    for (int j = i + 1; j < calibration.rig.size(); ++j) {
      report["pairs"].push_back(
          {{"cameras", {calibration.rig.cameras[i].name, calibration.rig.cameras[j].name}},
           {"baseline_mm", calibration.rig.BaselineMm(i, j)},
           {"axis_angle_deg", calibration.rig.AxisAngleDeg(i, j)}});
    }
  }
  if (accuracy_against_truth != nullptr) report["truth"] = RigAccuracyJson(*accuracy_against_truth);
  return report;
}

void WriteCalibrationReport(const RigCalibration& calibration, const BoardSpec& board,
                            const std::filesystem::path& path,
                            const RigAccuracy* accuracy_against_truth) {
  const nlohmann::json report = CalibrationReportJson(calibration, board, accuracy_against_truth);
  WriteFileAtomically(path, [&](std::ostream& out) { out << report.dump(2) << '\n'; });
}

void PrintCalibrationReport(const RigCalibration& calibration, std::ostream& out) {
  out << "camera      rms px  views  rejected  fx        fy        cx       cy       k1       "
         "k2       k3\n";
  for (size_t c = 0; c < calibration.cameras.size(); ++c) {
    const CameraCalibrationResult& result = calibration.cameras[c];
    const Camera& camera = calibration.rig.cameras[c];
    char line[256];
    std::snprintf(
        line, sizeof(line),
        "%-10s  %6.3f  %5d  %8zu  %-8.2f  %-8.2f  %-7.2f  %-7.2f  %-+7.4f  %-+7.4f  %s\n",
        result.name.c_str(), result.rms_px, result.views_used, result.views_rejected.size(),
        camera.fx, camera.fy, camera.cx, camera.cy, camera.distortion.k1, camera.distortion.k2,
        result.k3_estimated ? Format("%+.4f", camera.distortion.k3).c_str() : "held at 0");
    out << line;
  }
  out << "overall rms " << Format("%.3f", calibration.rms_px) << " px, "
      << calibration.bundle_adjustment.outlier_corners << " outlier corners\n";
  for (int i = 0; i < calibration.rig.size(); ++i) {
    for (int j = i + 1; j < calibration.rig.size(); ++j) {
      out << calibration.rig.cameras[i].name << '-' << calibration.rig.cameras[j].name
          << "  baseline " << Format("%.2f", calibration.rig.BaselineMm(i, j)) << " mm  axis angle "
          << Format("%.2f", calibration.rig.AxisAngleDeg(i, j)) << " deg\n";
    }
  }
  for (const CameraCalibrationResult& result : calibration.cameras) {
    const auto worst = std::max_element(
        result.view_errors.begin(), result.view_errors.end(),
        [](const ViewError& a, const ViewError& b) { return a.rms_px < b.rms_px; });
    if (worst == result.view_errors.end()) continue;
    out << result.name << " worst view " << worst->name << ": rms " << Format("%.3f", worst->rms_px)
        << " px, max " << Format("%.3f", worst->max_px) << " px over " << worst->corners
        << " corners\n";
  }
  for (const CameraCalibrationResult& result : calibration.cameras) {
    for (const RejectedView& view : result.views_rejected) {
      out << "rejected " << view.name << ": " << view.reason << '\n';
    }
  }
}

}  // namespace facecap
