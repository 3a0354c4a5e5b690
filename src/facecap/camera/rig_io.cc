#include "facecap/camera/rig_io.h"

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "facecap/geometry/rotation.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {
namespace fs = std::filesystem;

namespace {

// Strict orthonormality is checked on the matrix as written in the file, before it becomes a
// quaternion (which would silently re-orthonormalise it).
constexpr double kRotationTolerance = 1e-6;

class CameraReader {
 public:
  CameraReader(const cv::FileNode& node, std::string where) : node_(node), where_(where) {}

  cv::FileNode Field(const std::string& field) const {
    const cv::FileNode value = node_[field];
    if (value.empty() || value.isNone()) {
      throw BadInput(where_ + ": field '" + field + "'", "is missing",
                     "every camera needs name, image_width, image_height, K, dist, R and t");
    }
    return value;
  }

  int Int(const std::string& field) const {
    const cv::FileNode value = Field(field);
    if (!value.isInt()) throw BadInput(where_ + ": field '" + field + "'", "must be an integer");
    return static_cast<int>(value);
  }

  cv::Mat Matrix(const std::string& field, int rows, int cols) const {
    const cv::FileNode value = Field(field);
    cv::Mat matrix;
    try {
      value >> matrix;
    } catch (const cv::Exception&) {
      matrix.release();
    }
    if (matrix.empty()) {
      throw BadInput(where_ + ": field '" + field + "'", "must be an opencv-matrix");
    }
    // dist may be written as 1x5 or 5x1.
    if (matrix.total() == static_cast<size_t>(rows * cols) && (rows == 1 || cols == 1)) {
      matrix = matrix.reshape(1, rows);
    }
    if (matrix.rows != rows || matrix.cols != cols) {
      throw BadInput(where_ + ": field '" + field + "'",
                     "must be " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " +
                         std::to_string(matrix.rows) + "x" + std::to_string(matrix.cols));
    }
    matrix.convertTo(matrix, CV_64F);
    if (!cv::checkRange(matrix)) {
      throw BadInput(where_ + ": field '" + field + "'", "holds a number that is not finite");
    }
    return matrix;
  }

 private:
  cv::FileNode node_;
  std::string where_;
};

Camera ReadCamera(const cv::FileNode& node, const std::string& source, int index) {
  std::string where = source + ": camera " + std::to_string(index);
  if (!node.isMap()) throw BadInput(where, "must be a map of the camera's fields");
  const cv::FileNode name_node = node["name"];
  if (name_node.isString()) where += " '" + static_cast<std::string>(name_node) + "'";
  const CameraReader reader(node, where);

  Camera camera;
  const cv::FileNode name = reader.Field("name");
  if (!name.isString()) throw BadInput(where + ": field 'name'", "must be a string");
  camera.name = static_cast<std::string>(name);
  camera.image_width = reader.Int("image_width");
  camera.image_height = reader.Int("image_height");

  const cv::Mat k = reader.Matrix("K", 3, 3);
  if (k.at<double>(0, 1) != 0 || k.at<double>(1, 0) != 0 || k.at<double>(2, 0) != 0 ||
      k.at<double>(2, 1) != 0 || k.at<double>(2, 2) != 1) {
    throw BadInput(where + ": field 'K'", "must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  camera.fx = k.at<double>(0, 0);
  camera.fy = k.at<double>(1, 1);
  camera.cx = k.at<double>(0, 2);
  camera.cy = k.at<double>(1, 2);

  const cv::Mat dist = reader.Matrix("dist", 1, 5);
  camera.distortion =
      Distortion::FromArray({dist.at<double>(0), dist.at<double>(1), dist.at<double>(2),
                             dist.at<double>(3), dist.at<double>(4)});

  Eigen::Matrix3d rotation;
  cv::cv2eigen(reader.Matrix("R", 3, 3), rotation);
  if (!IsRotationMatrix(rotation, kRotationTolerance)) {
    throw BadInput(where + ": field 'R'",
                   "is not a rotation (must be orthonormal with det +1 to 1e-6; det = " +
                       std::to_string(rotation.determinant()) + ")");
  }
  Eigen::Vector3d translation;
  cv::cv2eigen(reader.Matrix("t", 3, 1), translation);
  camera.cam_from_rig = Rigid3(rotation, translation);
  return camera;
}

}  // namespace

Rig ReadRig(const fs::path& path) {
  const std::string source = path.string();
  if (!fs::is_regular_file(path)) {
    throw BadInput(source, "no such rig file", "run facecap calibrate to make one");
  }
  cv::FileStorage storage;
  try {
    storage.open(source, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& error) {
    throw BadInput(source, "is not a YAML file OpenCV can read: " + error.err,
                   "a rig file is OpenCV FileStorage YAML starting with %YAML:1.0");
  }
  if (!storage.isOpened()) {
    throw BadInput(source, "cannot be opened as OpenCV FileStorage YAML");
  }
  const cv::FileNode cameras = storage["cameras"];
  if (cameras.empty() || cameras.isNone()) {
    throw BadInput(source + ": field 'cameras'", "is missing",
                   "a rig file holds a sequence 'cameras'");
  }
  if (!cameras.isSeq()) throw BadInput(source + ": field 'cameras'", "must be a sequence");

  Rig rig;
  int index = 0;
  for (const cv::FileNode& node : cameras) rig.cameras.push_back(ReadCamera(node, source, index++));
  ValidateRig(rig, source);
  return rig;
}

void WriteRig(const Rig& rig, const fs::path& path) {
  ValidateRig(rig, path.string());
  AtomicFile file(path);
  {
    cv::FileStorage storage(file.temporary_path().string(),
                            cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!storage.isOpened()) {
      throw Failure(path.string(), "cannot open for writing", "check that the folder is writable");
    }
    storage << "cameras"
            << "[";
    for (const Camera& camera : rig.cameras) {
      cv::Mat k, rotation, translation;
      cv::eigen2cv(camera.K(), k);
      cv::eigen2cv(camera.cam_from_rig.RotationMatrix(), rotation);
      cv::eigen2cv(camera.cam_from_rig.translation, translation);
      const std::array<double, 5> dist_values = camera.distortion.ToArray();
      const cv::Mat dist = cv::Mat(1, 5, CV_64F, const_cast<double*>(dist_values.data())).clone();
      storage << "{"
              << "name" << camera.name << "image_width" << camera.image_width << "image_height"
              << camera.image_height << "K" << k << "dist" << dist << "R" << rotation << "t"
              << translation << "}";
    }
    storage << "]";
    storage.release();
  }
  file.Commit();
}

}  // namespace facecap
