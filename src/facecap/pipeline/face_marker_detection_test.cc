// The marker detector on the standard take's face, against the simulator's truth: the detector's
// own tests use synthetic discs on a shaded plane; a face adds lips, eyelids, the eyes' and the
// mouth's dark insides and markers seen up to 70 deg from face on. There the fast detector must
// still equal the reference, and find the markers the truth says are visible.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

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
  int images = 0, visible = 0, found = 0, compared = 0, fully_seen = 0;
  double fully_seen_sum2 = 0;
  for (int frame = 0; frame < kFrames; ++frame) {
    const FaceTakeRenderer::FrameTruth truth = renderer.Render(frame);
    for (size_t camera = 0; camera < truth.images.size(); ++camera) {
      ++images;
      const MarkerDetectionResult result = detector.Detect(truth.images[camera]);
      for (size_t m = 0; m < truth.centre_px[camera].size(); ++m) {
        if (!IsVisible(truth.visible_fraction[camera][m], truth.view_angle_deg[camera][m]))
          continue;
        ++visible;
        const Eigen::Vector2d& centre = truth.centre_px[camera][m];
        double nearest = kFoundPx;
        for (const MarkerDetection& d : result.detections)
          nearest = std::min(nearest, std::hypot(d.x_px - centre.x(), d.y_px - centre.y()));
        if (nearest == kFoundPx) continue;
        ++found;
        if (truth.visible_fraction[camera][m] < 0.95) continue;
        ++fully_seen;
        fully_seen_sum2 += nearest * nearest;
      }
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
  const double recall = static_cast<double>(found) / visible;
  const double fully_seen_rms_px = std::sqrt(fully_seen_sum2 / fully_seen);
  std::printf(
      "%d of %d visible markers found within %.1f px in %d images (%.4f), centroid RMS %.4f px "
      "over the %d fully seen; %d detections compared\n",
      found, visible, kFoundPx, images, recall, fully_seen_rms_px, fully_seen, compared);
  // Measured: 3466 of 3496 (0.9914), centroid RMS 0.068 px. The misses: markers 66-70 deg from
  // face on, and lower-lip markers that the blur joins to the lit lip.
  EXPECT_GT(recall, 0.99);
  EXPECT_LT(fully_seen_rms_px, 0.08);  // Issue 5's bound.
  EXPECT_GT(compared, 300);
}

}  // namespace
}  // namespace facecap
