#include "facecap/recon/correspondence.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "facecap/util/error.h"

namespace facecap {
namespace {

// The key window is widened by this factor over its first-order size: it covers the curvature
// of the key (a tangent) and the anisotropy of the lens distortion, and costs only a few more
// exact segment tests. Candidates are always confirmed by the exact segment test.
constexpr double kKeyWindowMargin = 2.0;
// A ray this close to the baseline plane's edge (90 degrees from the common view) has no usable
// key; no marker camera sees that far off axis.
constexpr double kMinKeyDenominator = 1e-6;

}  // namespace

void CorrespondenceOptions::Check() const {
  depth_range.Check();
  if (!(epipolar_tolerance_px > 0) || !std::isfinite(epipolar_tolerance_px)) {
    throw BadInput("correspondence: epipolar_tolerance_px", "must be a finite distance > 0 px",
                   "a few times the detector's centroid noise plus the calibration error");
  }
}

CorrespondenceSearch::CorrespondenceSearch(const Rig& rig, const CorrespondenceOptions& options)
    : rig_(rig), options_(options) {
  options_.Check();
  if (rig_.size() < 2) throw BadInput("rig", "correspondence needs at least two cameras");
  depth_axis_ = DepthAxis::OfCamera(rig_.cameras.front());
  for (int i = 0; i < rig_.size(); ++i) {
    for (int j = i + 1; j < rig_.size(); ++j) {
      const Camera& camera_i = rig_.cameras[i];
      const Camera& camera_j = rig_.cameras[j];
      const Eigen::Vector3d baseline =
          (camera_j.CenterInRig() - camera_i.CenterInRig()).normalized();
      const Eigen::Vector3d view = camera_i.OpticalAxisInRig() + camera_j.OpticalAxisInRig();
      Eigen::Vector3d u = view - view.dot(baseline) * baseline;
      if (u.norm() < 1e-9) u = baseline.unitOrthogonal();
      u.normalize();
      const Eigen::Vector3d v = baseline.cross(u);
      pairs_.push_back({i, j, camera_i.cam_from_rig.rotation * u,
                        camera_i.cam_from_rig.rotation * v, camera_j.cam_from_rig.rotation * u,
                        camera_j.cam_from_rig.rotation * v});
    }
  }
}

void CorrespondenceSearch::SetDetections(
    std::span<const std::vector<Eigen::Vector2d>> pixels_per_camera) {
  const int camera_count = rig_.size();
  if (static_cast<int>(pixels_per_camera.size()) != camera_count) {
    throw BadInput("detections",
                   "got detections for " + std::to_string(pixels_per_camera.size()) +
                       " cameras, the rig has " + std::to_string(camera_count),
                   "pass one (possibly empty) list per camera, in rig order");
  }
  node_offsets_.assign(camera_count + 1, 0);
  nodes_.clear();
  for (int camera = 0; camera < camera_count; ++camera) {
    const Camera& intrinsics = rig_.cameras[camera];
    const Eigen::Matrix3d rig_from_cam_rotation = intrinsics.cam_from_rig.rotation.transpose();
    node_offsets_[camera] = static_cast<int>(nodes_.size());
    const std::vector<Eigen::Vector2d>& pixels = pixels_per_camera[camera];
    for (size_t detection = 0; detection < pixels.size(); ++detection) {
      if (!pixels[detection].allFinite()) {
        throw BadInput(
            "detections: camera '" + intrinsics.name + "', detection " + std::to_string(detection),
            "pixel coordinates are not finite");
      }
      Node node;
      node.camera = camera;
      node.pixel = pixels[detection];
      node.normalized = intrinsics.PixelToNormalized(node.pixel);
      node.ray_in_rig = rig_from_cam_rotation * node.normalized.homogeneous();
      node.px_per_normalized = PixelsPerNormalizedUnit(intrinsics, node.normalized);
      nodes_.push_back(node);
    }
  }
  node_offsets_[camera_count] = static_cast<int>(nodes_.size());

  const int node_total = node_count();
  segments_.resize(static_cast<size_t>(node_total) * camera_count);
  for (int node = 0; node < node_total; ++node) {
    const Camera& own = rig_.cameras[nodes_[node].camera];
    const Eigen::Vector3d center_in_rig = own.CenterInRig();
    for (int camera = 0; camera < camera_count; ++camera) {
      segments_[static_cast<size_t>(node) * camera_count + camera] =
          camera == nodes_[node].camera
              ? EpipolarSegment{}
              : EpipolarSegmentOfRay(center_in_rig, nodes_[node].ray_in_rig, rig_.cameras[camera],
                                     depth_axis_, options_.depth_range);
    }
  }

  partners_.resize(node_total);
  for (std::vector<int>& partners : partners_) partners.clear();
  const double tolerance_px = options_.epipolar_tolerance_px;
  for (const PairGeometry& pair : pairs_) {
    // Keys of camera j's detections, and the widest key window any of them needs: the key's
    // gradient in normalised coordinates times the tolerance in normalised units there.
    sorted_keys_.clear();
    double window = 0;
    for (int node = node_offsets_[pair.camera_j]; node < node_offsets_[pair.camera_j + 1]; ++node) {
      const Eigen::Vector3d h = nodes_[node].normalized.homogeneous();
      const double denominator = pair.u_in_j.dot(h);
      if (denominator < kMinKeyDenominator) continue;
      const double key = pair.v_in_j.dot(h) / denominator;
      const Eigen::Vector2d gradient =
          (pair.v_in_j.head<2>() - key * pair.u_in_j.head<2>()) / denominator;
      window = std::max(window, gradient.norm() * tolerance_px / nodes_[node].px_per_normalized);
      sorted_keys_.push_back({key, node});
    }
    std::sort(sorted_keys_.begin(), sorted_keys_.end());
    window *= kKeyWindowMargin;
    for (int node = node_offsets_[pair.camera_i]; node < node_offsets_[pair.camera_i + 1]; ++node) {
      const Eigen::Vector3d h = nodes_[node].normalized.homogeneous();
      const double denominator = pair.u_in_i.dot(h);
      if (denominator < kMinKeyDenominator) continue;
      const double key = pair.v_in_i.dot(h) / denominator;
      auto it =
          std::lower_bound(sorted_keys_.begin(), sorted_keys_.end(), KeyedNode{key - window, 0});
      for (; it != sorted_keys_.end() && it->key <= key + window; ++it) {
        if (IsConsistent(node, it->node)) AddPartner(node, it->node);
      }
    }
  }
  for (std::vector<int>& partners : partners_) std::sort(partners.begin(), partners.end());
}

bool CorrespondenceSearch::IsConsistent(int node_a, int node_b) const {
  const Node& a = nodes_[node_a];
  const Node& b = nodes_[node_b];
  const double tolerance_px = options_.epipolar_tolerance_px;
  return Segment(node_a, b.camera).DistanceTo(b.normalized) * b.px_per_normalized <= tolerance_px &&
         Segment(node_b, a.camera).DistanceTo(a.normalized) * a.px_per_normalized <= tolerance_px;
}

void CorrespondenceSearch::AddPartner(int node_a, int node_b) {
  partners_[node_a].push_back(node_b);
  partners_[node_b].push_back(node_a);
}

bool CorrespondenceSearch::AreConsistent(int node_a, int node_b) const {
  const std::vector<int>& partners = partners_[node_a];
  return std::binary_search(partners.begin(), partners.end(), node_b);
}

int CorrespondenceSearch::CountAmbiguousNodes() const {
  int ambiguous = 0;
  for (const std::vector<int>& partners : partners_) {
    // Partners are sorted by node, hence grouped by camera.
    for (size_t k = 1; k < partners.size(); ++k) {
      if (nodes_[partners[k]].camera == nodes_[partners[k - 1]].camera) {
        ++ambiguous;
        break;
      }
    }
  }
  return ambiguous;
}

void CorrespondenceSearch::EnumerateTuples(std::vector<CandidateTuple>* tuples) const {
  tuples->clear();
  tuple_members_.clear();
  for (int node = 0; node < node_count(); ++node) {
    stack_.assign(1, node);
    ExtendTuple(&stack_, tuples);
  }
}

// Depth-first over the partners of the first member in increasing camera order, so that each
// tuple is produced once, from its lowest-camera member.
void CorrespondenceSearch::ExtendTuple(std::vector<int>* members,
                                       std::vector<CandidateTuple>* tuples) const {
  const int last_camera = nodes_[members->back()].camera;
  for (const int candidate : partners_[members->front()]) {
    if (nodes_[candidate].camera <= last_camera) continue;
    bool consistent = true;
    for (size_t k = 1; k < members->size() && consistent; ++k) {
      consistent = AreConsistent((*members)[k], candidate);
    }
    if (!consistent) continue;
    members->push_back(candidate);
    tuples->push_back({static_cast<int>(tuple_members_.size()), static_cast<int>(members->size())});
    tuple_members_.insert(tuple_members_.end(), members->begin(), members->end());
    ExtendTuple(members, tuples);
    members->pop_back();
  }
}

}  // namespace facecap
