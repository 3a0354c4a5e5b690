#include "facecap/calib/pose_averaging.h"

#include <Eigen/SVD>
#include <algorithm>
#include <numbers>

namespace facecap {
namespace {

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double cosine = std::clamp(0.5 * ((a.transpose() * b).trace() - 1.0), -1.0, 1.0);
  return std::acos(cosine);
}

double Median(std::vector<double> values) {
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  if (values.size() % 2 == 1) return values[middle];
  const double upper = values[middle];
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + middle));
}

}  // namespace

Rigid3 RobustAveragePose(const std::vector<Rigid3>& samples) {
  const size_t count = samples.size();
  size_t medoid = 0;
  double best_sum = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < count; ++i) {
    double sum = 0;
    for (size_t j = 0; j < count; ++j)
      sum += AngleBetween(samples[i].rotation, samples[j].rotation);
    if (sum < best_sum) {
      best_sum = sum;
      medoid = i;
    }
  }
  std::vector<double> angles;
  for (const Rigid3& sample : samples) {
    angles.push_back(AngleBetween(samples[medoid].rotation, sample.rotation));
  }
  const double limit = std::max(3.0 * Median(angles), 0.5 * std::numbers::pi / 180.0);

  Eigen::Matrix3d rotation_sum = Eigen::Matrix3d::Zero();
  std::array<std::vector<double>, 3> translations;
  for (size_t i = 0; i < count; ++i) {
    if (angles[i] > limit) continue;
    rotation_sum += samples[i].rotation;
    for (int axis = 0; axis < 3; ++axis) translations[axis].push_back(samples[i].translation[axis]);
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation_sum,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d sign = Eigen::Matrix3d::Identity();
  sign(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d rotation = svd.matrixU() * sign * svd.matrixV().transpose();
  const Eigen::Vector3d translation(Median(translations[0]), Median(translations[1]),
                                    Median(translations[2]));
  return Rigid3(rotation, translation);
}

}  // namespace facecap
