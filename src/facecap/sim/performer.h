#pragma once

// What the face take needs from a face model: its triangles, markers, contraction names,
// named expressions and a deformation. The face layer's model is adapted to it
// (face_performer.h); tests use a small sphere head (sphere_performer.h) so that the simulator's
// own behaviour is tested on a scene whose truth is simple.
//
// Everything is in the face frame: origin at the head's centre at eye level, x toward the
// subject's left, y up, z out of the face through the nose; mm.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "facecap/geometry/rigid3.h"

namespace facecap {

struct PerformerMarker {
  std::string name;
  std::string group;  // rigid, eye_left, eye_right, mouth, brow_left, ...
  std::string role;   // upper_lid, lower_lid, corner_left, lower_left, ...
  double diameter_mm = 6;
};

struct PerformerShape {
  std::vector<Eigen::Vector3d> vertices;          // Face frame, mm.
  std::vector<Eigen::Vector3d> vertex_normals;    // Unit, outward.
  std::vector<Eigen::Vector3d> marker_positions;  // In marker order.
  std::vector<Eigen::Vector3d> marker_normals;    // Unit surface normals at the markers.
  // How the jaw bone moved from the neutral face: x_face = R x_neutral + t for a point it carries
  // rigidly (the lower teeth). Identity for a head without a jaw.
  Rigid3 jaw_from_neutral_jaw;
};

class Performer {
 public:
  virtual ~Performer() = default;

  virtual const std::vector<Eigen::Vector3i>& triangles() const = 0;
  virtual const std::vector<PerformerMarker>& markers() const = 0;
  // Contraction entries: one per muscle, then mouth_open, eyelid_left, eyelid_right.
  virtual const std::vector<std::string>& contraction_names() const = 0;
  // neutral, happiness, surprise, anger, sadness (and whatever else the model names).
  virtual Eigen::VectorXd Expression(const std::string& name) const = 0;
  virtual PerformerShape Deform(const Eigen::VectorXd& contractions) const = 0;

  int ContractionIndex(const std::string& name) const;  // -1 when absent.
};

}  // namespace facecap
