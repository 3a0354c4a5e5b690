#pragma once

// Cross-view correspondence candidates (paper section 3.3, NOTES.md, generalised to N cameras):
// which detections of different cameras may image the same marker. Two detections a (camera i)
// and b (camera j) are *consistent* when b lies within the tolerance of a's epipolar segment in
// j and a within the tolerance of b's segment in i (segments for the working depth range). A
// *tuple* is a set of detections, at most one per camera, that are pairwise consistent: the
// N-camera form of the paper's consistent triple.
//
// Speed: per rig the pair geometry is precomputed; per frame each detection is undistorted once.
// Detections of one pair of cameras are indexed by their epipolar plane: every plane through the
// baseline of cameras i and j meets both images in corresponding epipolar lines, so a key that
// names the plane (the tangent of its angle about the baseline) is equal for corresponding
// detections. Candidates of a detection are found by a binary search in the other camera's
// sorted keys and only those are tested against the segment: O(n log n) per pair instead of
// n^2 segment tests.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "facecap/camera/epipolar.h"
#include "facecap/camera/rig.h"

namespace facecap {

struct CorrespondenceOptions {
  DepthRange depth_range;
  // Largest distance, in pixels, of a detection from the epipolar segment of its partner. 1 px
  // is some 7 times the centroids' error on the standard take and above a good calibration's
  // residual; 2 px let one marker seen by a single camera pair with a blob near it in another
  // (1.0% of points wrong on the standard take, 0.64% at 1 px with the reprojection limit
  // below). A rig calibrated worse needs more.
  double epipolar_tolerance_px = 1.0;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

// Detection `detection` of camera `camera` in one frame.
struct ViewRef {
  int camera = 0;
  int detection = 0;
  bool operator==(const ViewRef&) const = default;
};

// A pairwise-consistent tuple: `size` node indices from CorrespondenceSearch::TupleMembers(),
// starting at `first_member`, in increasing camera order.
struct CandidateTuple {
  int first_member = 0;
  int size = 0;
};

// The consistency graph of one frame's detections. Nodes number every detection of every camera,
// camera by camera: node = NodeOffset(camera) + detection.
class CorrespondenceSearch {
 public:
  // Throws facecap::Error (kBadInput) for bad options or a rig of fewer than two cameras.
  CorrespondenceSearch(const Rig& rig, const CorrespondenceOptions& options);

  // Sets one frame's detections (pixel centroids, per camera in rig order) and builds the
  // consistency graph. Throws facecap::Error (kBadInput) naming the camera and detection when
  // there is not one list per camera or a pixel is not finite.
  void SetDetections(std::span<const std::vector<Eigen::Vector2d>> pixels_per_camera);

  const Rig& rig() const { return rig_; }
  const CorrespondenceOptions& options() const { return options_; }
  int node_count() const { return static_cast<int>(nodes_.size()); }
  int NodeOffset(int camera) const { return node_offsets_[camera]; }
  ViewRef View(int node) const {
    return {nodes_[node].camera, node - NodeOffset(nodes_[node].camera)};
  }
  const Eigen::Vector2d& Pixel(int node) const { return nodes_[node].pixel; }
  // Undistorted normalised coordinates of the detection in its camera.
  const Eigen::Vector2d& Normalized(int node) const { return nodes_[node].normalized; }
  // The detection's epipolar segment in `camera` (not its own).
  const EpipolarSegment& Segment(int node, int camera) const {
    return segments_[static_cast<size_t>(node) * rig_.size() + camera];
  }
  // Consistent partners of `node` in every other camera, in increasing node order.
  std::span<const int> Partners(int node) const { return partners_[node]; }
  bool AreConsistent(int node_a, int node_b) const;
  // Nodes with more than one consistent partner in some other camera.
  int CountAmbiguousNodes() const;

  // Every pairwise-consistent tuple of >= 2 detections, each once, members in camera order.
  // Reuses the vectors' storage.
  void EnumerateTuples(std::vector<CandidateTuple>* tuples) const;
  std::span<const int> TupleMembers(const CandidateTuple& tuple) const {
    return std::span<const int>(tuple_members_).subspan(tuple.first_member, tuple.size);
  }

 private:
  struct Node {
    int camera = 0;
    Eigen::Vector2d pixel;
    Eigen::Vector2d normalized;
    Eigen::Vector3d ray_in_rig;  // Not unit: R^T (x_n, y_n, 1).
    double px_per_normalized = 1;
  };
  // Precomputed geometry of cameras i < j: the basis (u, v) of the plane normal to the
  // baseline, u toward the cameras' common view, expressed in each camera's frame.
  struct PairGeometry {
    int camera_i = 0;
    int camera_j = 0;
    Eigen::Vector3d u_in_i, v_in_i, u_in_j, v_in_j;
  };
  struct KeyedNode {
    double key;
    int node;
    bool operator<(const KeyedNode& other) const { return key < other.key; }
  };

  bool IsConsistent(int node_a, int node_b) const;
  void AddPartner(int node_a, int node_b);
  void ExtendTuple(std::vector<int>* members, std::vector<CandidateTuple>* tuples) const;

  Rig rig_;
  CorrespondenceOptions options_;
  DepthAxis depth_axis_;
  std::vector<PairGeometry> pairs_;
  std::vector<Eigen::Vector3d> centers_in_rig_;
  std::vector<Eigen::Matrix3d> rig_from_cam_rotations_;

  // Per frame, storage reused from frame to frame.
  std::vector<int> node_offsets_;
  std::vector<Node> nodes_;
  std::vector<EpipolarSegment> segments_;
  std::vector<std::vector<int>> partners_;
  std::vector<KeyedNode> sorted_keys_;
  mutable std::vector<int> tuple_members_;
  mutable std::vector<int> stack_;
};

}  // namespace facecap
