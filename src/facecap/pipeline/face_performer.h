#pragma once

// The face model as the simulator's performer (sim/performer.h): the default head, its markers
// and its rig, deformed sequentially (face/deformation.h, kSequential) as Parke and Waters' code
// does, so that the linear solver is held against a model it does not exactly share (issue 9
// item 7). Used by facecap demo, facecap bench and the pipeline's tests to simulate the standard
// take.

#include "facecap/face/deformation.h"
#include "facecap/face/face_model.h"
#include "facecap/sim/performer.h"

namespace facecap {

class FacePerformer final : public Performer {
 public:
  // Keeps a reference to `model`, which must outlive the performer.
  explicit FacePerformer(const FaceModel& model);

  const std::vector<Eigen::Vector3i>& triangles() const override { return triangles_; }
  const std::vector<PerformerMarker>& markers() const override { return markers_; }
  const std::vector<std::string>& contraction_names() const override { return names_; }
  Eigen::VectorXd Expression(const std::string& name) const override;
  PerformerShape Deform(const Eigen::VectorXd& contractions) const override;

 private:
  const FaceModel& model_;
  FaceDeformer deformer_;
  std::vector<Eigen::Vector3i> triangles_;
  std::vector<PerformerMarker> markers_;
  std::vector<std::string> names_;
};

}  // namespace facecap
