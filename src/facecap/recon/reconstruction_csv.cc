#include "facecap/recon/reconstruction_csv.h"

#include <algorithm>
#include <string>

namespace facecap {

DetectionsCsvWriter::DetectionsCsvWriter(const std::filesystem::path& path)
    : csv_(path, {"frame", "camera", "x_px", "y_px", "area_px", "roundness"}) {}

void DetectionsCsvWriter::AddImage(int frame, int camera,
                                   std::span<const MarkerDetection> detections) {
  for (const MarkerDetection& detection : detections) {
    csv_.AddRow(
        {frame, camera, detection.x_px, detection.y_px, detection.area_px, detection.roundness});
  }
}

Points3dCsvWriter::Points3dCsvWriter(const std::filesystem::path& path)
    : csv_(path, {"frame", "point", "x_mm", "y_mm", "z_mm", "cameras", "reproj_px"}) {}

void Points3dCsvWriter::AddFrame(int frame, const FrameReconstruction& reconstruction) {
  for (size_t p = 0; p < reconstruction.points.size(); ++p) {
    const ReconstructedPoint& point = reconstruction.points[p];
    const Eigen::Vector3d& position = point.position_in_rig;
    csv_.AddRow({frame, static_cast<int>(p), position.x(), position.y(), position.z(),
                 CameraListOf(reconstruction.ViewsOf(point)), point.reprojection_rms_px});
  }
}

std::string CameraListOf(std::span<const ViewRef> views) {
  std::vector<int> cameras;
  cameras.reserve(views.size());
  for (const ViewRef& view : views) cameras.push_back(view.camera);
  std::sort(cameras.begin(), cameras.end());
  std::string text;
  for (size_t k = 0; k < cameras.size(); ++k) {
    if (k > 0) text += ';';
    text += std::to_string(cameras[k]);
  }
  return text;
}

}  // namespace facecap
