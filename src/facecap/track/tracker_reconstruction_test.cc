// The tracker on points reconstructed from the paper's three cameras (recon/reconstruction.h):
// the truth markers of a scripted take projected into every camera with 0.1 px of noise, then
// corresponded and triangulated, so that the tracker meets reconstruction's noise (larger in
// depth than across) and its occasional wrong or missing points.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "facecap/camera/standard_rigs.h"
#include "facecap/geometry/rotation.h"
#include "facecap/recon/reconstruction.h"
#include "facecap/track/synthetic_take.h"
#include "facecap/track/tracker.h"

namespace facecap {
namespace {

TEST(TrackerReconstructionTest, LabelsAndHeadPoseFromThreeCameraReconstructions) {
  const Rig rig = MakePaperRig();
  const MarkerTemplate layout = MakeTestTemplate();
  TakeScript script;
  script.rig_from_face = [](int f) {
    const double s = f / 30.0;
    return HeadPose(25 * std::sin(0.9 * s), 10 * std::sin(0.7 * s), 5 * std::sin(0.5 * s),
                    {30 * std::sin(0.6 * s), 10 * std::sin(0.8 * s), 20 * std::sin(0.4 * s)});
  };
  script.expression = [](int f) {
    return TestExpression{0.5 - 0.5 * std::cos(f * 0.15), 0.3, 0.5 - 0.5 * std::cos(f * 0.1)};
  };
  Reconstructor reconstructor(rig);
  Tracker tracker(layout);
  std::mt19937 random(23);
  std::normal_distribution<double> noise_px(0.0, 0.1);
  int labelled = 0, wrong = 0, missing = 0;
  double rotation_sq = 0, translation_sq = 0;
  const int frames = 90;
  for (int f = 0; f < frames; ++f) {
    const ScriptedFrame truth = MakeScriptedFrame(layout, script, f);
    std::vector<std::vector<Eigen::Vector2d>> pixels(rig.cameras.size());
    for (size_t c = 0; c < rig.cameras.size(); ++c) {
      for (const Eigen::Vector3d& marker : truth.truth_in_rig) {
        const std::optional<Eigen::Vector2d> pixel = rig.cameras[c].Project(marker);
        if (pixel)
          pixels[c].push_back(*pixel + Eigen::Vector2d(noise_px(random), noise_px(random)));
      }
    }
    const FrameReconstruction reconstruction = reconstructor.Reconstruct(pixels);
    std::vector<Eigen::Vector3d> points;
    for (const ReconstructedPoint& point : reconstruction.points)
      points.push_back(point.position_in_rig);
    const TrackedFrame result = tracker.Track(f, f / 30.0, points);
    ASSERT_TRUE(result.labelled) << "frame " << f << ": " << result.message;
    for (int m = 0; m < layout.size(); ++m) {
      if (!result.markers[m].valid()) {
        ++missing;
        continue;
      }
      ++labelled;
      if ((result.markers[m].position_in_rig - truth.truth_in_rig[m]).norm() > 1.5) ++wrong;
    }
    rotation_sq += std::pow(RotationAngleBetween(result.rig_from_face.RotationQuaternion(),
                                                 truth.rig_from_face.RotationQuaternion()) *
                                180 / M_PI,
                            2);
    translation_sq +=
        (result.rig_from_face.translation - truth.rig_from_face.translation).squaredNorm();
  }
  const double rotation_rms_deg = std::sqrt(rotation_sq / frames);
  const double translation_rms_mm = std::sqrt(translation_sq / frames);
  std::printf(
      "reconstructed take, %d frames: %d labelled samples, %d off by more than 1.5 mm, %d "
      "missing; head pose RMS %.4f deg, %.4f mm; cases 1/2/3 = %d/%d/%d\n",
      frames, labelled, wrong, missing, rotation_rms_deg, translation_rms_mm,
      tracker.summary().cases.at(1), tracker.summary().cases.at(2), tracker.summary().cases.at(3));
  EXPECT_EQ(wrong, 0);
  EXPECT_LE(missing,
            frames * layout.size() / 100);  // Reconstruction may lose a point now and then.
  // Seven rigid markers with about 0.2 mm of depth noise each: about 0.12 deg.
  EXPECT_LT(rotation_rms_deg, 0.15);
  EXPECT_LT(translation_rms_mm, 0.2);
  EXPECT_EQ(tracker.summary().discarded_frames, 0);
}

}  // namespace
}  // namespace facecap
