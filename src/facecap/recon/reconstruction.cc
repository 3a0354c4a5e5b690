#include "facecap/recon/reconstruction.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <string>

#include "facecap/util/error.h"

namespace facecap {

void ReconstructionOptions::Check() const {
  correspondence.Check();
  triangulation.Check();
  if (!(max_pair_isolation_mm >= 0) || !std::isfinite(max_pair_isolation_mm)) {
    throw BadInput("reconstruction options: max_pair_isolation_mm",
                   "must be finite and >= 0 (0: off)");
  }
  if (min_points_for_isolation < 2) {
    throw BadInput("reconstruction options: min_points_for_isolation", "must be at least 2");
  }
}

namespace {

const ReconstructionOptions& Checked(const ReconstructionOptions& options) {
  options.Check();
  return options;
}

}  // namespace

Reconstructor::Reconstructor(const Rig& rig, const ReconstructionOptions& options)
    : options_(Checked(options)), search_(rig, options.correspondence) {
  if (rig.size() > kMaxTriangulationViews) {
    throw BadInput("rig", "reconstruction supports at most " +
                              std::to_string(kMaxTriangulationViews) + " cameras");
  }
  depth_axis_ = DepthAxis::OfCamera(rig.cameras.front());
}

FrameReconstruction Reconstructor::Reconstruct(
    std::span<const std::vector<Eigen::Vector2d>> pixels_per_camera) {
  FrameReconstruction frame;
  Reconstruct(pixels_per_camera, &frame);
  return frame;
}

bool Reconstructor::AllFree(std::span<const int> members) const {
  return std::all_of(members.begin(), members.end(),
                     [&](int node) { return point_of_node_[node] < 0; });
}

bool Reconstructor::IsRetriedCandidate(std::span<const int> members, size_t retried_count) const {
  const std::vector<Candidate>& candidates = candidates_by_size_[members.size()];
  for (size_t c = 0; c < retried_count; ++c) {
    const std::span<const int> retried = std::span<const int>(candidate_members_)
                                             .subspan(candidates[c].first_member, members.size());
    if (std::equal(members.begin(), members.end(), retried.begin())) return true;
  }
  return false;
}

void Reconstructor::EvaluateTuple(std::span<const int> members, ReconstructionCounts* counts) {
  views_.clear();
  for (const int node : members) {
    views_.push_back(
        {&rig().cameras[search_.View(node).camera], search_.Pixel(node), search_.Normalized(node)});
  }
  const TriangulatedPoint point = Triangulate(views_, options_.triangulation);
  if (!point.ok()) {
    counts->rejected_by_reprojection += point.status == TriangulationStatus::kReprojectionTooLarge;
    return;
  }
  const double depth = depth_axis_.DepthOf(point.point_in_rig);
  if (depth < options_.correspondence.depth_range.near_mm ||
      depth > options_.correspondence.depth_range.far_mm) {
    ++counts->rejected_by_depth;
    return;
  }
  Candidate candidate;
  candidate.cost = point.reprojection_rms_px;
  candidate.position_in_rig = point.point_in_rig;
  candidate.first_member = static_cast<int>(candidate_members_.size());
  candidate.size = std::popcount(point.views_used);
  candidate.retried = point.dropped_view >= 0;
  for (size_t k = 0; k < members.size(); ++k) {
    if ((point.views_used >> k) & 1) candidate_members_.push_back(members[k]);
  }
  candidates_by_size_[candidate.size].push_back(candidate);
}

void Reconstructor::AcceptCandidates(int size, FrameReconstruction* frame) {
  std::vector<Candidate>& candidates = candidates_by_size_[size];
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
  for (const Candidate& candidate : candidates) {
    const std::span<const int> members =
        std::span<const int>(candidate_members_).subspan(candidate.first_member, candidate.size);
    bool taken = false;
    for (const int node : members) {
      if (point_of_node_[node] < 0) continue;
      taken = true;
      // A cheaper tuple of the same size took this detection: the cost decided.
      if (size_of_node_[node] == size) decided_by_cost_[point_of_node_[node]] = 1;
    }
    if (taken) continue;
    const int point_index = static_cast<int>(frame->points.size());
    frame->points.push_back({candidate.position_in_rig, candidate.cost,
                             static_cast<int>(frame->views.size()), candidate.size});
    decided_by_cost_.push_back(0);
    for (const int node : members) {
      frame->views.push_back(search_.View(node));
      point_of_node_[node] = point_index;
      size_of_node_[node] = size;
    }
    frame->counts.retried_without_worst_view += candidate.retried;
  }
}

void Reconstructor::EvaluateNearTriples(ReconstructionCounts* counts) {
  for (int a = 0; a < search_.node_count(); ++a) {
    if (point_of_node_[a] >= 0) continue;
    const std::span<const int> partners = search_.Partners(a);
    for (size_t i = 0; i < partners.size(); ++i) {
      for (size_t j = i + 1; j < partners.size(); ++j) {
        const int b = partners[i], c = partners[j];
        if (search_.View(b).camera == search_.View(c).camera || search_.AreConsistent(b, c) ||
            point_of_node_[b] >= 0 || point_of_node_[c] >= 0)
          continue;
        std::array<int, 3> members = {a, b, c};
        std::sort(members.begin(), members.end());
        EvaluateTuple(members, counts);
      }
    }
  }
}

void Reconstructor::DropIsolatedPairs(FrameReconstruction* frame) {
  std::vector<ReconstructedPoint>& points = frame->points;
  const int point_count = static_cast<int>(points.size());
  const double limit2 = options_.max_pair_isolation_mm * options_.max_pair_isolation_mm;
  kept_index_.assign(point_count, 0);
  int kept = 0;
  for (int i = 0; i < point_count; ++i) {
    bool isolated = points[i].view_count == 2;
    for (int j = 0; isolated && j < point_count; ++j) {
      isolated =
          j == i || (points[j].position_in_rig - points[i].position_in_rig).squaredNorm() > limit2;
    }
    kept_index_[i] = isolated ? -1 : kept++;
  }
  if (kept == point_count) return;
  frame->counts.isolated_pairs = point_count - kept;
  kept_views_.clear();
  for (int i = 0; i < point_count; ++i) {
    if (kept_index_[i] < 0) continue;
    ReconstructedPoint point = points[i];
    const std::span<const ViewRef> views = frame->ViewsOf(point);
    point.first_view = static_cast<int>(kept_views_.size());
    kept_views_.insert(kept_views_.end(), views.begin(), views.end());
    points[kept_index_[i]] = point;
    decided_by_cost_[kept_index_[i]] = decided_by_cost_[i];
  }
  points.resize(kept);
  decided_by_cost_.resize(kept);
  frame->views.swap(kept_views_);
  for (int& point : point_of_node_) {
    if (point >= 0) point = kept_index_[point];
  }
}

void Reconstructor::Reconstruct(std::span<const std::vector<Eigen::Vector2d>> pixels_per_camera,
                                FrameReconstruction* frame) {
  search_.SetDetections(pixels_per_camera);
  frame->points.clear();
  frame->views.clear();
  ReconstructionCounts& counts = frame->counts;
  counts = {};
  const int node_count = search_.node_count();
  counts.detections = node_count;
  counts.ambiguous_detections = search_.CountAmbiguousNodes();

  search_.EnumerateTuples(&tuples_);
  const int max_size = rig().size();
  tuples_by_size_.resize(max_size + 1);
  candidates_by_size_.resize(max_size + 1);
  for (int size = 0; size <= max_size; ++size) {
    tuples_by_size_[size].clear();
    candidates_by_size_[size].clear();
  }
  for (size_t t = 0; t < tuples_.size(); ++t) {
    tuples_by_size_[tuples_[t].size].push_back(static_cast<int>(t));
  }
  candidate_members_.clear();
  point_of_node_.assign(node_count, -1);
  size_of_node_.assign(node_count, 0);
  decided_by_cost_.clear();

  for (int size = max_size; size >= 2; --size) {
    // Candidates of this size filed so far came from larger tuples by the retry: a tuple equal
    // to one of them would be triangulated again to the same result.
    const size_t retried_count = candidates_by_size_[size].size();
    for (const int t : tuples_by_size_[size]) {
      const std::span<const int> members = search_.TupleMembers(tuples_[t]);
      if (AllFree(members) && !IsRetriedCandidate(members, retried_count)) {
        EvaluateTuple(members, &counts);
      }
    }
    AcceptCandidates(size, frame);
    // The triples failing one pairwise test, among the detections the consistent tuples left.
    if (size == 3) {
      candidates_by_size_[size].clear();
      EvaluateNearTriples(&counts);
      AcceptCandidates(size, frame);
    }
  }

  if (options_.max_pair_isolation_mm > 0 &&
      static_cast<int>(frame->points.size()) >= options_.min_points_for_isolation) {
    DropIsolatedPairs(frame);
  }
  counts.points = static_cast<int>(frame->points.size());
  counts.resolved_by_cost =
      static_cast<int>(std::count(decided_by_cost_.begin(), decided_by_cost_.end(), 1));
  for (int node = 0; node < node_count; ++node) {
    if (point_of_node_[node] >= 0) continue;
    ++counts.dropped_detections;
    counts.single_view_detections += search_.Partners(node).empty();
  }
}

}  // namespace facecap
