// The marker detector on the standard take's face, against the simulator's truth: the detector's
// own tests use synthetic discs on a shaded plane; a face adds lips, eyelids, the eyes' and the
// mouth's dark insides and markers seen up to 70 deg from face on. There the fast detector must
// still equal the reference, and find the markers the truth says are visible.

#include <gtest/gtest.h>

#include <cstdio>

#include "facecap/detect/detection_accuracy.h"
#include "facecap/detect/marker_detector.h"
#include "facecap/detect/reference_marker_detector.h"
#include "facecap/face/face_model.h"
#include "facecap/pipeline/standard_take.h"
#include "facecap/sim/face_performer.h"
#include "facecap/sim/marker_visibility.h"

namespace facecap {
namespace {

// The standard take (its script is timed over its 300 frames: a shorter take moves faster) and
// its first second, the still start and the first words, rendered.
constexpr int kTakeFrames = 300;
constexpr int kFrames = 30;
constexpr double kFoundPx = 1.0;

TEST(FaceMarkerDetection, TheFastDetectorEqualsTheReferenceOnTheFaceAndFindsItsMarkers) {
  const Rig rig = StandardTakeRig();
  const FaceModel model = DefaultFaceModel();
  const FacePerformer performer(model);
  FaceTakeOptions take_options = StandardTakeOptions(rig, kTakeFrames);
  take_options.show_progress = false;
  FaceTakeRenderer renderer(rig, performer, take_options);
  const MarkerDetectorOptions options;
  MarkerDetector detector(options);
  // Nearest first, one to one, as facecap detect --evaluate holds a take's detections.
  DetectionAccuracyOptions accuracy_options;
  accuracy_options.match_radius_px = kFoundPx;
  DetectionAccuracyEvaluator evaluator(accuracy_options);
  int compared = 0;
  for (int frame = 0; frame < kFrames; ++frame) {
    const FaceTakeRenderer::FrameTruth truth = renderer.Render(frame);
    for (size_t camera = 0; camera < truth.images.size(); ++camera) {
      const MarkerDetectionResult result = detector.Detect(truth.images[camera]);
      std::vector<TruthProjection> projections;
      for (size_t m = 0; m < truth.centre_px[camera].size(); ++m) {
        const double fraction = truth.visible_fraction[camera][m];
        projections.push_back({truth.centre_px[camera][m].x(), truth.centre_px[camera][m].y(),
                               fraction, IsVisible(fraction, truth.view_angle_deg[camera][m])});
      }
      std::vector<DetectedPoint> detected;
      for (const MarkerDetection& d : result.detections) detected.push_back({d.x_px, d.y_px});
      evaluator.AddImage(projections, detected);
      if (frame % 10 != 6) continue;
      const std::vector<MarkerDetection> reference =
          ReferenceDetectMarkers(truth.images[camera], options);
      ASSERT_EQ(reference.size(), result.detections.size()) << "frame " << frame;
      for (size_t d = 0; d < reference.size(); ++d) {
        const std::string where =
            "frame " + std::to_string(frame) + " camera " + std::to_string(camera);
        EXPECT_NEAR(reference[d].x_px, result.detections[d].x_px, 1e-9) << where;
        EXPECT_NEAR(reference[d].y_px, result.detections[d].y_px, 1e-9) << where;
        EXPECT_EQ(reference[d].area_px, result.detections[d].area_px) << where;
        EXPECT_NEAR(reference[d].contrast, result.detections[d].contrast, 1e-6) << where;
      }
      compared += static_cast<int>(reference.size());
    }
  }
  const DetectionAccuracy accuracy = evaluator.Result();
  std::printf(
      "%d of %d visible markers found within %.1f px in %d images (%.4f), centroid RMS %.4f px "
      "over the %d fully seen; %d detections compared\n",
      accuracy.visible_found, accuracy.visible, kFoundPx, accuracy.images, accuracy.recall,
      accuracy.full_rms_px, accuracy.full_matched, compared);
  // Measured: 3466 of 3496 (0.9914), centroid RMS 0.068 px. The misses: markers 66-70 deg from
  // face on, and lower-lip markers that the blur joins to the lit lip.
  EXPECT_GT(accuracy.recall, 0.99);
  EXPECT_LT(accuracy.full_rms_px, 0.08);  // Issue 5's bound.
  EXPECT_GT(compared, 300);
}

}  // namespace
}  // namespace facecap
