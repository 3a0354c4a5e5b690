#include "facecap/pipeline/head_pose_refinement.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "facecap/face/face_model.h"
#include "facecap/pipeline/frame_set_processor.h"
#include "facecap/pipeline/standard_take.h"
#include "facecap/sim/face_performer.h"

namespace facecap {
namespace {

// The standard take's first 90 frame-sets: the still start and the first turns of the head
// (up to some 20 deg of yaw), where one camera loses a temple.
constexpr int kFrames = 90;

struct PoseErrors {
  double rotation_sum_deg2 = 0, translation_sum_mm2 = 0;
  int frames = 0;
  double RotationRmsDeg() const { return std::sqrt(rotation_sum_deg2 / frames); }
  double TranslationRmsMm() const { return std::sqrt(translation_sum_mm2 / frames); }
  void Add(const Rigid3& estimate, const Rigid3& truth) {
    rotation_sum_deg2 += std::pow(
        Eigen::AngleAxisd(estimate.rotation * truth.rotation.transpose()).angle() * 180 / M_PI, 2);
    translation_sum_mm2 += (estimate.translation - truth.translation).squaredNorm();
    ++frames;
  }
};

// Against truth/head_pose of the same frames, the same pipeline with the refinement off: the
// images of the rigid markers, the single-view temples among them, take the error below
// issue 8's bounds (0.1 deg, 0.2 mm) where the triangulated markers alone do not.
TEST(HeadPoseRefinement, TheRigidMarkersImagesBringThePoseWithinIssueEightsBounds) {
  const Rig rig = StandardTakeRig();
  const FaceModel model = DefaultFaceModel();
  const FacePerformer performer(model);
  FaceTakeOptions take_options = StandardTakeOptions(rig, kFrames);
  take_options.show_progress = false;
  FaceTakeRenderer renderer(rig, performer, take_options);
  PipelineOptions refined_options, plain_options;
  plain_options.head_pose.enabled = false;
  FrameSetProcessor refined(rig, model, refined_options), plain(rig, model, plain_options);
  PoseErrors refined_errors, plain_errors;
  for (int frame = 0; frame < kFrames; ++frame) {
    const FaceTakeRenderer::FrameTruth truth = renderer.Render(frame);
    const FrameSetResult a = refined.Process(frame, truth.time_s, truth.images);
    const FrameSetResult b = plain.Process(frame, truth.time_s, truth.images);
    ASSERT_TRUE(a.tracked.labelled && b.tracked.labelled) << "frame " << frame;
    refined_errors.Add(a.tracked.rig_from_face, truth.rig_from_face);
    plain_errors.Add(b.tracked.rig_from_face, truth.rig_from_face);
  }
  std::printf(
      "head pose RMS over %d frames: refined %.4f deg %.4f mm, triangulated only %.4f deg "
      "%.4f mm\n",
      kFrames, refined_errors.RotationRmsDeg(), refined_errors.TranslationRmsMm(),
      plain_errors.RotationRmsDeg(), plain_errors.TranslationRmsMm());
  EXPECT_LT(refined_errors.RotationRmsDeg(), 0.1);
  EXPECT_LT(refined_errors.TranslationRmsMm(), 0.2);
  EXPECT_LT(refined_errors.RotationRmsDeg(), 0.7 * plain_errors.RotationRmsDeg());
}

TEST(HeadPoseRefinement, BadOptionsAreRejected) {
  HeadPoseRefinementOptions options;
  options.ambiguity_px = 0.5 * options.association_px;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace facecap
