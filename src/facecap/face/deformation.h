#pragma once

// Deforming the face model by a contraction vector (paper section 5.1, Eqs. 3-5).
//
// Two modes:
//  - kLinear: every muscle's displacement is computed on the neutral mesh and scaled by its
//    contraction, x' = x + sum_j c_j m_j (Eq. 3): exactly linear in c, as the solver's QP
//    assumes. The jaw and the eyelids contribute their unit-contraction displacement (the chord
//    of their rotation) times c.
//  - kSequential: muscles act one after another on the already deformed positions, as in Parke
//    and Waters' code, then the jaw and the eyelids rotate by c times their angle. Not linear:
//    the simulator uses it, so the solver is tested against a model it does not exactly share.

#include <Eigen/Core>
#include <vector>

#include "facecap/face/face_model.h"
#include "facecap/face/muscle_rig.h"

namespace facecap {

enum class DeformMode { kLinear, kSequential };

struct DeformedFace {
  std::vector<Eigen::Vector3d> vertices;          // Face frame, mm.
  std::vector<Eigen::Vector3d> vertex_normals;    // Unit, area-weighted.
  std::vector<Eigen::Vector3d> marker_positions;  // In layout order.
  std::vector<Eigen::Vector3d> marker_normals;    // Unit surface normals at the markers.
};

// Precomputes, per muscle, the vertices it can move and their unit displacements, so a
// deformation of the default head takes well under a millisecond to a few. Keeps a reference to
// `model`, which must outlive it.
class FaceDeformer {
 public:
  explicit FaceDeformer(const FaceModel& model);

  // contractions: ContractionCount(model.muscles) entries (ContractionNames). Throws
  // facecap::Error (kBadInput) on a wrong size.
  DeformedFace Deform(const Eigen::VectorXd& contractions, DeformMode mode) const;

  // Vertices only (no normals, no markers).
  std::vector<Eigen::Vector3d> DeformVertices(const Eigen::VectorXd& contractions,
                                              DeformMode mode) const;

  // The markers' positions alone, in layout order: Deform's marker_positions, at a small part
  // of its cost. In both modes a vertex moves by its own position only, so deforming just the
  // vertices of the markers' triangles gives the same positions (the sequential muscle fit
  // evaluates this many times a frame).
  std::vector<Eigen::Vector3d> DeformMarkers(const Eigen::VectorXd& contractions,
                                             DeformMode mode) const;

  const FaceModel& model() const { return model_; }

 private:
  // Vertex indices below are into a Part's `vertices`.
  struct Influence {  // Vertices a part of the rig moves and their displacement at c = 1.
    std::vector<int> vertices;
    std::vector<Eigen::Vector3d> unit_displacements;
  };
  struct Turn {  // A rotation about an axis, with a per-vertex angle at c = 1.
    Eigen::Vector3d point;
    Eigen::Vector3d axis;
    std::vector<int> vertices;
    std::vector<double> unit_angles;
  };
  // The rig's action on a set of mesh vertices (all of them, or the markers' triangles').
  struct Part {
    std::vector<int> vertices;                // Mesh vertex indices.
    std::vector<Eigen::Vector3d> neutral_mm;  // Their neutral positions, side by side.
    std::vector<Influence> linear;            // One per contraction entry.
    std::vector<std::vector<int>> reach;      // Per muscle: vertices it may reach in sequence.
    std::vector<Turn> turns;                  // Jaw, eyelid left, eyelid right.
  };

  static Part MakePart(const FaceModel& model, std::vector<int> vertices);
  void CheckSize(const Eigen::VectorXd& contractions) const;
  // The deformed positions of `part.vertices`, in that order.
  std::vector<Eigen::Vector3d> DeformPart(const Part& part, const Eigen::VectorXd& contractions,
                                          DeformMode mode) const;

  const FaceModel& model_;
  std::vector<WatersField> muscle_fields_;  // Per linear muscle, in rig order.
  Part mesh_;
  Part marker_triangles_;
  // Per marker: its triangle's corners as indices into marker_triangles_.vertices.
  std::vector<Eigen::Vector3i> marker_corners_;
};

// Convenience for a single deformation (builds a FaceDeformer).
DeformedFace Deform(const FaceModel& model, const Eigen::VectorXd& contractions, DeformMode mode);

// The basis matrix M of Eq. 5: 3 rows per marker (x, y, z in layout order), one column per
// muscle then the mouth opening (eyelids excluded); column j holds the marker displacements at
// unit contraction j in linear mode, so g = M c.
Eigen::MatrixXd MarkerBasis(const FaceModel& model);

// Ratio of the largest to the smallest singular value (infinite when rank deficient).
double ConditionNumber(const Eigen::MatrixXd& matrix);

}  // namespace facecap
