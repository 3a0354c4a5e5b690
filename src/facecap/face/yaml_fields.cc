#include "facecap/face/yaml_fields.h"

#include <cmath>

#include "facecap/util/error.h"

namespace facecap {

YamlFields::YamlFields(const cv::FileNode& node, std::string where)
    : node_(node), where_(std::move(where)) {
  if (!node_.isMap()) throw BadInput(where_, "must be a map of fields");
}

bool YamlFields::Has(const std::string& field) const {
  const cv::FileNode value = node_[field];
  return !value.empty() && !value.isNone();
}

cv::FileNode YamlFields::Field(const std::string& field) const {
  if (!Has(field)) throw BadInput(where_ + ": field '" + field + "'", "is missing");
  return node_[field];
}

std::string YamlFields::String(const std::string& field) const {
  const cv::FileNode value = Field(field);
  if (!value.isString()) throw BadInput(where_ + ": field '" + field + "'", "must be a string");
  return static_cast<std::string>(value);
}

double YamlFields::Double(const std::string& field) const {
  const cv::FileNode value = Field(field);
  if (!value.isReal() && !value.isInt()) {
    throw BadInput(where_ + ": field '" + field + "'", "must be a number");
  }
  const double number = static_cast<double>(value);
  if (!std::isfinite(number)) {
    throw BadInput(where_ + ": field '" + field + "'", "must be a finite number");
  }
  return number;
}

double YamlFields::DoubleOr(const std::string& field, double fallback) const {
  return Has(field) ? Double(field) : fallback;
}

int YamlFields::Int(const std::string& field) const {
  const cv::FileNode value = Field(field);
  if (!value.isInt()) throw BadInput(where_ + ": field '" + field + "'", "must be an integer");
  return static_cast<int>(value);
}

Eigen::Vector3d YamlFields::Vector3(const std::string& field) const {
  const cv::FileNode value = Field(field);
  if (!value.isSeq() || value.size() != 3) {
    throw BadInput(where_ + ": field '" + field + "'", "must be a list of 3 numbers [x, y, z]");
  }
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    const cv::FileNode item = value[k];
    if (!item.isReal() && !item.isInt()) {
      throw BadInput(where_ + ": field '" + field + "'", "must be a list of 3 numbers [x, y, z]");
    }
    v[k] = static_cast<double>(item);
    if (!std::isfinite(v[k])) {
      throw BadInput(where_ + ": field '" + field + "'", "holds a number that is not finite");
    }
  }
  return v;
}

Eigen::Vector3d YamlFields::Vector3Or(const std::string& field,
                                      const Eigen::Vector3d& fallback) const {
  return Has(field) ? Vector3(field) : fallback;
}

cv::FileStorage OpenYaml(const std::string& path_or_text, const std::string& name,
                         bool from_memory) {
  cv::FileStorage storage;
  try {
    const int flags = cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML |
                      (from_memory ? cv::FileStorage::MEMORY : 0);
    storage.open(path_or_text, flags);
  } catch (const cv::Exception& error) {
    throw BadInput(name, "is not valid FileStorage YAML: " + error.msg,
                   "the file starts with '%YAML:1.0' and follows OpenCV's YAML");
  }
  if (!storage.isOpened()) throw BadInput(name, "cannot be opened", "check the path");
  return storage;
}

void WriteVector3(std::ostream& out, const Eigen::Vector3d& v) {
  out << "[ " << v.x() << ", " << v.y() << ", " << v.z() << " ]";
}

}  // namespace facecap
