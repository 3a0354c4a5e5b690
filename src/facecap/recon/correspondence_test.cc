#include "facecap/recon/correspondence.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "facecap/camera/standard_rigs.h"
#include "facecap/recon/face_points_scene.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// A noisy frame with spurious blobs scattered over every image.
std::vector<std::vector<Eigen::Vector2d>> NoisyFrameWithBlobs(const Rig& rig, unsigned seed) {
  FacePointsSceneOptions options;
  options.seed = seed;
  options.noise_px = 0.3;
  std::vector<std::vector<Eigen::Vector2d>> pixels = MakeFacePointsScene(rig, options).pixels;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479);
  for (auto& camera_pixels : pixels) {
    for (int k = 0; k < 20; ++k) camera_pixels.emplace_back(u(rng), v(rng));
  }
  return pixels;
}

// The definition, tested the slow way: every pair of detections of different cameras, each
// within the tolerance of the other's segment (public epipolar functions only).
bool ConsistentByDefinition(const Rig& rig, int camera_a, const Eigen::Vector2d& a, int camera_b,
                            const Eigen::Vector2d& b, const CorrespondenceOptions& options) {
  const EpipolarSegment a_in_b =
      EpipolarSegmentOfPixel(rig, camera_a, a, camera_b, options.depth_range);
  const EpipolarSegment b_in_a =
      EpipolarSegmentOfPixel(rig, camera_b, b, camera_a, options.depth_range);
  return DistanceToSegmentPx(a_in_b, rig.cameras[camera_b], b) <= options.epipolar_tolerance_px &&
         DistanceToSegmentPx(b_in_a, rig.cameras[camera_a], a) <= options.epipolar_tolerance_px;
}

TEST(CorrespondenceSearch, PartnersEqualTheBruteForceDefinition) {
  for (const Rig& rig : {MakePaperRig(), MakeArcRig(4)}) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const auto pixels = NoisyFrameWithBlobs(rig, seed);
      CorrespondenceSearch search(rig, {});
      search.SetDetections(pixels);
      int edges = 0;
      for (int a = 0; a < search.node_count(); ++a) {
        const ViewRef view_a = search.View(a);
        std::set<int> expected;
        for (int b = 0; b < search.node_count(); ++b) {
          const ViewRef view_b = search.View(b);
          if (view_b.camera == view_a.camera) continue;
          if (ConsistentByDefinition(rig, view_a.camera, pixels[view_a.camera][view_a.detection],
                                     view_b.camera, pixels[view_b.camera][view_b.detection],
                                     search.options())) {
            expected.insert(b);
          }
        }
        const std::span<const int> partners = search.Partners(a);
        EXPECT_EQ(std::set<int>(partners.begin(), partners.end()), expected) << "node " << a;
        edges += static_cast<int>(expected.size());
      }
      EXPECT_GT(edges, search.node_count());  // The test saw real candidates.
    }
  }
}

TEST(CorrespondenceSearch, TuplesAreEveryPairwiseConsistentSetOnce) {
  const Rig rig = MakePaperRig();
  const auto pixels = NoisyFrameWithBlobs(rig, 7);
  CorrespondenceSearch search(rig, {});
  search.SetDetections(pixels);
  std::vector<CandidateTuple> tuples;
  search.EnumerateTuples(&tuples);
  std::set<std::vector<int>> found;
  for (const CandidateTuple& tuple : tuples) {
    const std::span<const int> members = search.TupleMembers(tuple);
    EXPECT_TRUE(found.insert(std::vector<int>(members.begin(), members.end())).second)
        << "a tuple came twice";
  }
  // Brute force over one-or-no detection per camera.
  std::set<std::vector<int>> expected;
  const int n0 = static_cast<int>(pixels[0].size()), n1 = static_cast<int>(pixels[1].size()),
            n2 = static_cast<int>(pixels[2].size());
  for (int a = -1; a < n0; ++a) {
    for (int b = -1; b < n1; ++b) {
      for (int c = -1; c < n2; ++c) {
        std::vector<int> members;
        if (a >= 0) members.push_back(search.NodeOffset(0) + a);
        if (b >= 0) members.push_back(search.NodeOffset(1) + b);
        if (c >= 0) members.push_back(search.NodeOffset(2) + c);
        if (members.size() < 2) continue;
        bool consistent = true;
        for (size_t i = 0; i < members.size(); ++i) {
          for (size_t j = i + 1; j < members.size(); ++j) {
            consistent = consistent && search.AreConsistent(members[i], members[j]);
          }
        }
        if (consistent) expected.insert(members);
      }
    }
  }
  EXPECT_EQ(found, expected);
  EXPECT_GT(expected.size(), 60u);
}

TEST(CorrespondenceSearch, RejectsBadInput) {
  const Rig rig = MakePaperRig();
  CorrespondenceOptions options;
  options.epipolar_tolerance_px = -1;
  EXPECT_THROW(CorrespondenceSearch(rig, options), Error);
  CorrespondenceSearch search(rig, {});
  EXPECT_THROW(search.SetDetections(std::vector<std::vector<Eigen::Vector2d>>(4)), Error);
}

}  // namespace
}  // namespace facecap
