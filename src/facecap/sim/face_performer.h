#pragma once

// The face layer's model as a performer: its mesh, marker layout and muscle rig, deformed in
// sequential mode (muscles one after another, as in Parke and Waters' code), so that the solver
// is later tested against a model it does not exactly share (issue 3, item 5).

#include <filesystem>

#include "facecap/face/deformation.h"
#include "facecap/face/face_model.h"
#include "facecap/sim/performer.h"

namespace facecap {

class FacePerformer final : public Performer {
 public:
  explicit FacePerformer(FaceModel model);
  FacePerformer(const FacePerformer&) = delete;
  FacePerformer& operator=(const FacePerformer&) = delete;

  const std::vector<Eigen::Vector3i>& triangles() const override {
    return model_.neutral_mesh.triangles;
  }
  const std::vector<PerformerMarker>& markers() const override { return markers_; }
  const std::vector<std::string>& contraction_names() const override { return names_; }
  Eigen::VectorXd Expression(const std::string& name) const override;
  PerformerShape Deform(const Eigen::VectorXd& contractions) const override;

  const FaceModel& model() const { return model_; }
  void WriteLayout(const std::filesystem::path& path) const;

 private:
  FaceModel model_;
  FaceDeformer deformer_;  // Refers to model_.
  std::vector<PerformerMarker> markers_;
  std::vector<std::string> names_;
};

// The default face, or the default head with a user's face rig (`rig_path`), or a user's head
// (`obj_path`) with its rig. Throws facecap::Error (kBadInput) naming the file.
FaceModel LoadSimulatedFace(const std::filesystem::path& rig_path,
                            const std::filesystem::path& obj_path);

}  // namespace facecap
