#pragma once

// A minimal performer for tests and benchmarks: a sphere head (radius 90 mm) with markers on its
// front, eyes whose lid markers close, a jaw that lowers the lower face and two "muscles" that
// move the mouth corners. Deformation is a few closed-form displacements, so its truth is simple.

#include "facecap/sim/performer.h"

namespace facecap {

class SpherePerformer final : public Performer {
 public:
  explicit SpherePerformer(int rings = 40);

  const std::vector<Eigen::Vector3i>& triangles() const override { return triangles_; }
  const std::vector<PerformerMarker>& markers() const override { return markers_; }
  const std::vector<std::string>& contraction_names() const override { return names_; }
  Eigen::VectorXd Expression(const std::string& name) const override;
  PerformerShape Deform(const Eigen::VectorXd& contractions) const override;

 private:
  Eigen::Vector3d Displace(const Eigen::Vector3d& point, const Eigen::VectorXd& c) const;

  std::vector<Eigen::Vector3d> vertices_;
  std::vector<Eigen::Vector3i> triangles_;
  std::vector<PerformerMarker> markers_;
  std::vector<Eigen::Vector3d> marker_directions_;
  std::vector<std::string> names_;
};

}  // namespace facecap
