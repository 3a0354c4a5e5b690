// The stress preset's props on the default face head (issue 4): teeth when the mouth opens, the
// occluder, the black camera. Only the frames looked at are rendered.

#include <gtest/gtest.h>

#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>

#include "facecap/camera/standard_rigs.h"
#include "facecap/face/face_model.h"
#include "facecap/sim/face_performer.h"
#include "facecap/sim/face_take.h"

namespace facecap {
namespace {

// The stress take of 300 frames: surprise holds the mouth open around frame 105, the occluder
// passes over frames 90-101, camera 1 is black over frames 165-174.
constexpr int kClosedFrame = 0;
constexpr int kBeforeOcclusionFrame = 89;
constexpr int kOccludedFrame = 96;
constexpr int kOpenFrame = 105;
constexpr int kDarkFrame = 168;
// Teeth (albedo 0.95) come out above this grey level, the skin around the mouth near 85.
constexpr int kBrightGrey = 150;

struct Scene {
  Rig rig;
  FacePerformer performer{DefaultFaceModel()};
  FaceTakeOptions options = FaceTakeOptions::Stress();
  Scene() {
    StandardRigOptions rig_options;
    rig = MakePaperRig(rig_options);
    options.show_progress = false;
    options.target_in_rig = StandardRigTargetInRig(rig, rig_options);
  }
};

// Pixels of camera 0 at least kBrightGrey inside the mouth (the box spanned by the lip markers'
// projections, between the corners and between the upper and lower lip) and farther than 6 px
// from every marker's projection (seen or not): bright blobs that are not markers. Also the
// tallest run of them in one column.
struct BrightInMouth {
  int pixels = 0;
  int tallest_px = 0;
};
BrightInMouth BrightNonMarkerPixelsInMouth(const FaceTakeRenderer::FrameTruth& truth,
                                           const std::vector<PerformerMarker>& markers) {
  const cv::Mat& image = truth.images[0];
  const std::vector<Eigen::Vector2d>& centres = truth.centre_px[0];
  Eigen::AlignedBox2d mouth;
  for (size_t m = 0; m < markers.size(); ++m) {
    if (markers[m].group == "mouth") mouth.extend(centres[m]);
  }
  BrightInMouth result;
  const int x0 = std::max(0, static_cast<int>(mouth.min().x()));
  const int x1 = std::min(image.cols - 1, static_cast<int>(mouth.max().x()));
  const int y0 = std::max(0, static_cast<int>(mouth.min().y()));
  const int y1 = std::min(image.rows - 1, static_cast<int>(mouth.max().y()));
  for (int x = x0; x <= x1; ++x) {
    int run = 0;
    for (int y = y0; y <= y1; ++y) {
      bool bright = image.at<uint8_t>(y, x) >= kBrightGrey;
      for (const Eigen::Vector2d& centre : centres) {
        if ((centre - Eigen::Vector2d(x, y)).norm() <= 6) bright = false;
      }
      run = bright ? run + 1 : 0;
      result.pixels += bright;
      result.tallest_px = std::max(result.tallest_px, run);
    }
  }
  return result;
}

double MeanAround(const cv::Mat& image, const Eigen::Vector2d& centre_px, int half) {
  const cv::Rect box(static_cast<int>(std::lround(centre_px.x())) - half,
                     static_cast<int>(std::lround(centre_px.y())) - half, 2 * half + 1,
                     2 * half + 1);
  return cv::mean(image(box & cv::Rect(0, 0, image.cols, image.rows)))[0];
}

TEST(FaceTakeFaceHeadTest, StressPropsShowOnTheFaceHead) {
  Scene scene;
  FaceTakeRenderer renderer(scene.rig, scene.performer, scene.options);
  const std::vector<PerformerMarker>& markers = scene.performer.markers();
  const int mouth_open = scene.performer.ContractionIndex("mouth_open");
  ASSERT_GE(mouth_open, 0);

  // Closed mouth: no teeth; the lips' markers are the only bright blobs there.
  const FaceTakeRenderer::FrameTruth closed = renderer.Render(kClosedFrame);
  EXPECT_EQ(closed.contractions[mouth_open], 0);
  EXPECT_EQ(BrightNonMarkerPixelsInMouth(closed, markers).pixels, 0);

  // The occluder hides markers the truth says it hides: those seen just before that the truth
  // says camera 0 no longer sees are dark (the occluder's albedo is 0.05; skin, markers and
  // background stay above 40), but for one the head's turn may hide instead.
  const FaceTakeRenderer::FrameTruth before = renderer.Render(kBeforeOcclusionFrame);
  const FaceTakeRenderer::FrameTruth occluded = renderer.Render(kOccludedFrame);
  int hidden = 0, dark_hidden = 0;
  for (size_t m = 0; m < markers.size(); ++m) {
    if (before.visible_fraction[0][m] < 0.9 || occluded.visible_fraction[0][m] != 0) continue;
    ++hidden;
    dark_hidden += MeanAround(occluded.images[0], occluded.centre_px[0][m], 1) < 30;
  }
  EXPECT_GE(dark_hidden, 3);
  EXPECT_GE(dark_hidden, hidden - 1);
  // And the markers the truth still sees are not dark.
  for (size_t m = 0; m < markers.size(); ++m) {
    if (occluded.visible_fraction[0][m] >= 0.9) {
      EXPECT_GT(MeanAround(occluded.images[0], occluded.centre_px[0][m], 1), 40) << markers[m].name;
    }
  }

  // Open mouth: bright teeth in the mouth, away from every marker, several pixels tall (some 240
  // px; the lit inside of the lips alone gives some 75).
  const FaceTakeRenderer::FrameTruth open = renderer.Render(kOpenFrame);
  EXPECT_GT(open.contractions[mouth_open], 0.5);
  const BrightInMouth teeth = BrightNonMarkerPixelsInMouth(open, markers);
  EXPECT_GE(teeth.pixels, 150);
  EXPECT_GE(teeth.tallest_px, 4);

  // The black camera: black while the others see the face, and no marker seen by it.
  const FaceTakeRenderer::FrameTruth dark = renderer.Render(kDarkFrame);
  EXPECT_LT(cv::mean(dark.images[1])[0], 8);
  EXPECT_GT(cv::mean(dark.images[0])[0], 30);
  for (double fraction : dark.visible_fraction[1]) EXPECT_EQ(fraction, 0);

  // events.csv's teeth spans (one per run of rendered frames): the open frame, not the closed one.
  std::set<int> teeth_frames;
  for (const PerformanceEvent& event : renderer.Events()) {
    if (event.event == "teeth") teeth_frames.insert(event.frame);
  }
  EXPECT_TRUE(teeth_frames.count(kOpenFrame));
  EXPECT_FALSE(teeth_frames.count(kClosedFrame));
}

// A lip marker's disc overhangs the mouth slit, more so as the mouth opens; the truth counts the
// overhang as seen (the disc lies in front of the cavity and the teeth), so the image must show
// it. On sharp, noise-free images, every pixel lying inside a seen lip marker's projected disc by
// half a pixel is as bright as the disc, in the closed and the open frame.
TEST(FaceTakeFaceHeadTest, LipMarkersShowWholeOverTheMouthSlit) {
  Scene scene;
  scene.options.passes = 1;
  scene.options.exposure_s = 0;
  scene.options.sensor.defocus_sigma_px = 0;
  scene.options.sensor.read_noise_dn = 0;
  scene.options.sensor.shot_noise_dn2_per_dn = 0;
  FaceTakeRenderer renderer(scene.rig, scene.performer, scene.options);
  const std::vector<PerformerMarker>& markers = scene.performer.markers();
  int checked = 0;
  for (int frame : {kClosedFrame, kOpenFrame}) {
    const FaceTakeRenderer::FrameTruth truth = renderer.Render(frame);
    for (int c = 0; c < scene.rig.size(); ++c) {
      const Camera& camera = scene.rig.cameras[c];
      for (size_t m = 0; m < markers.size(); ++m) {
        if (markers[m].group != "mouth" || truth.visible_fraction[c][m] < 0.95 ||
            truth.view_angle_deg[c][m] > 60)
          continue;
        // The disc's outline through the camera.
        const Eigen::Vector3d normal = truth.marker_normals_in_rig[m].normalized();
        const Eigen::Vector3d e1 = normal.cross(Eigen::Vector3d::UnitX()).normalized();
        const Eigen::Vector3d e2 = normal.cross(e1);
        std::vector<cv::Point2f> outline;
        for (int k = 0; k < 64; ++k) {
          const double angle = 2 * std::numbers::pi * k / 64;
          const std::optional<Eigen::Vector2d> point = camera.Project(
              truth.markers_in_rig[m] +
              0.5 * markers[m].diameter_mm * (std::cos(angle) * e1 + std::sin(angle) * e2));
          ASSERT_TRUE(point.has_value());
          outline.emplace_back(static_cast<float>(point->x()), static_cast<float>(point->y()));
        }
        const cv::Rect box =
            cv::boundingRect(outline) & cv::Rect(0, 0, camera.image_width, camera.image_height);
        const cv::Mat& image = truth.images[c];
        int brightest = 0, darkest = 255;
        for (int y = box.y; y < box.y + box.height; ++y) {
          for (int x = box.x; x < box.x + box.width; ++x) {
            if (cv::pointPolygonTest(outline, cv::Point2f(x, y), true) < 0.5) continue;
            brightest = std::max<int>(brightest, image.at<uint8_t>(y, x));
            darkest = std::min<int>(darkest, image.at<uint8_t>(y, x));
          }
        }
        EXPECT_GE(darkest, 0.8 * brightest)
            << markers[m].name << " in camera " << c << ", frame " << frame;
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 20);
}

// A fast turn smears each marker along its motion as a real exposure does: on a sharp,
// noise-free image of the stress preset's fastest frame, the grey along a marker's path climbs
// to the smear's height in a ramp, no step between neighbouring pixels above 0.23 of that
// height (0.16-0.17 here). Five passes over the 13 px a cheek marker travels drew it as five
// overlapping copies, a staircase with steps of 0.29-0.30 of the height.
TEST(FaceTakeFaceHeadTest, AFastTurnSmearsTheMarkersInsteadOfPrintingCopies) {
  Scene scene;
  scene.options.sensor.defocus_sigma_px = 0;
  scene.options.sensor.read_noise_dn = 0;
  scene.options.sensor.shot_noise_dn2_per_dn = 0;
  scene.options.sensor.vignetting = 0;
  FaceTakeRenderer renderer(scene.rig, scene.performer, scene.options);
  int fastest = 0;
  for (int frame = 0; frame < scene.options.frames; ++frame) {
    const double t = frame / scene.options.fps;
    if (renderer.performance().AngularSpeedDegPerS(t) >
        renderer.performance().AngularSpeedDegPerS(fastest / scene.options.fps))
      fastest = frame;
  }
  ASSERT_GT(renderer.performance().AngularSpeedDegPerS(fastest / scene.options.fps), 250);
  FaceTakeRenderer::FrameTruth truth;
  for (int frame = 0; frame <= fastest; ++frame) truth = renderer.Render(frame);
  const cv::Mat& image = truth.images[0];
  const std::vector<PerformerMarker>& markers = scene.performer.markers();
  int smears = 0;
  for (size_t m = 0; m < markers.size(); ++m) {
    if (truth.visible_fraction[0][m] < 1 || truth.view_angle_deg[0][m] > 40 ||
        markers[m].group.rfind("cheek", 0) != 0)
      continue;
    // The row through the marker's centre (the turn is a yaw: the smear runs along the rows).
    const int y = static_cast<int>(std::lround(truth.centre_px[0][m].y()));
    const int x = static_cast<int>(std::lround(truth.centre_px[0][m].x()));
    const cv::Mat row = image.row(y).colRange(std::max(0, x - 16), std::min(image.cols, x + 17));
    double lowest = 255, highest = 0;
    cv::minMaxLoc(row, &lowest, &highest);
    int largest_step = 0;
    for (int i = 1; i < row.cols; ++i)
      largest_step =
          std::max(largest_step, std::abs(row.at<uint8_t>(0, i) - row.at<uint8_t>(0, i - 1)));
    EXPECT_LE(largest_step, 0.23 * (highest - lowest)) << markers[m].name;
    ++smears;
  }
  EXPECT_GE(smears, 2);
}

}  // namespace
}  // namespace facecap
