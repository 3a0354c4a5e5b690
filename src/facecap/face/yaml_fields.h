#pragma once

// Reading the fields of a map in an OpenCV FileStorage YAML file (layout.yaml, the face rig),
// with errors that name the file, the item and the field.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <ostream>
#include <string>

namespace facecap {

class YamlFields {
 public:
  // where: "rig.yaml: muscle 3 'zygomatic_major_left'".
  YamlFields(const cv::FileNode& node, std::string where);

  bool Has(const std::string& field) const;
  std::string String(const std::string& field) const;
  double Double(const std::string& field) const;
  double DoubleOr(const std::string& field, double fallback) const;
  int Int(const std::string& field) const;
  Eigen::Vector3d Vector3(const std::string& field) const;
  Eigen::Vector3d Vector3Or(const std::string& field, const Eigen::Vector3d& fallback) const;
  const std::string& where() const { return where_; }

 private:
  cv::FileNode Field(const std::string& field) const;

  cv::FileNode node_;
  std::string where_;
};

// Opens a FileStorage YAML file (or, with from_memory, YAML text named `name`) for reading;
// throws facecap::Error (kBadInput) when it cannot be parsed.
cv::FileStorage OpenYaml(const std::string& path_or_text, const std::string& name,
                         bool from_memory = false);

// Writes "[ x, y, z ]" with the stream's precision.
void WriteVector3(std::ostream& out, const Eigen::Vector3d& v);

}  // namespace facecap
