#include "facecap/sim/face_take.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <sstream>

#include "facecap/camera/rig_io.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/io/csv.h"
#include "facecap/io/take_reader.h"
#include "facecap/sim/sphere_performer.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

// The paper's rig, as the simulator renders it by default.
Rig PaperRig(StandardRigOptions* options_out = nullptr) {
  StandardRigOptions options;
  if (options_out) *options_out = options;
  return MakePaperRig(options);
}

struct Take {
  fs::path folder;
  Rig rig;
};

// Takes are written once per test program and shared by the tests.
const Take& StressTake() {
  static const Take take = [] {
    Take t;
    t.folder = fs::temp_directory_path() / "facecap_face_take_test_stress";
    fs::remove_all(t.folder);
    StandardRigOptions rig_options;
    t.rig = PaperRig(&rig_options);
    FaceTakeOptions options = FaceTakeOptions::Stress();
    options.frames = 30;
    options.format = FrameFormat::kImages;
    options.show_progress = false;
    options.target_in_rig = StandardRigTargetInRig(t.rig, rig_options);
    WriteFaceTake(t.rig, SpherePerformer(), options, nullptr, t.folder);
    return t;
  }();
  return take;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << stream.rdbuf();
  return bytes.str();
}

// Mean grey level in the annulus [inner, outer] px around (u, v), and at the centre (3x3).
std::pair<double, double> CentreAndRing(const cv::Mat& image, double u, double v, double inner,
                                        double outer) {
  double ring = 0, centre = 0;
  int ring_count = 0, centre_count = 0;
  const int reach = static_cast<int>(std::ceil(outer));
  const int cu = static_cast<int>(std::lround(u)), cv_ = static_cast<int>(std::lround(v));
  for (int y = cv_ - reach; y <= cv_ + reach; ++y) {
    for (int x = cu - reach; x <= cu + reach; ++x) {
      if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) continue;
      const double r = std::hypot(x - u, y - v);
      const double value = image.at<uint8_t>(y, x);
      if (std::abs(x - cu) <= 1 && std::abs(y - cv_) <= 1) {
        centre += value;
        ++centre_count;
      }
      if (r >= inner && r <= outer) {
        ring += value;
        ++ring_count;
      }
    }
  }
  return {centre / std::max(1, centre_count), ring / std::max(1, ring_count)};
}

TEST(FaceTakeTest, TruthProjectionsLandOnBrightBlobs) {
  const Take& take = StressTake();
  TakeReader reader(take.folder);
  const CsvTable visibility = ReadCsv(take.folder / "truth" / "visibility.csv");
  const CsvTable markers = ReadCsv(take.folder / "truth" / "markers.csv");
  const CsvTable head_pose = ReadCsv(take.folder / "truth" / "head_pose.csv");
  const int frame_col = visibility.Column("frame"), camera_col = visibility.Column("camera");
  const int fraction_col = visibility.Column("visible_fraction");
  const int u_col = visibility.Column("u_px"), v_col = visibility.Column("v_px");
  std::map<std::pair<int, int>, std::vector<size_t>> rows_by_frame_camera;
  for (size_t row = 0; row < visibility.rows.size(); ++row) {
    rows_by_frame_camera[{static_cast<int>(visibility.Integer(row, frame_col)),
                          static_cast<int>(visibility.Integer(row, camera_col))}]
        .push_back(row);
  }
  const SpherePerformer performer;
  int visible_checked = 0, hidden_checked = 0;
  for (int frame = 0; frame < reader.frame_count(); frame += 4) {
    const std::vector<cv::Mat> images = reader.ReadFrameSet(frame);
    for (int camera = 0; camera < take.rig.size(); ++camera) {
      const Camera& cam = take.rig.cameras[camera];
      const std::vector<size_t>& rows = rows_by_frame_camera[{frame, camera}];
      ASSERT_EQ(rows.size(), performer.markers().size());
      for (size_t m = 0; m < rows.size(); ++m) {
        const size_t row = rows[m];
        const double u = visibility.Number(row, u_col), v = visibility.Number(row, v_col);
        const double fraction = visibility.Number(row, fraction_col);
        if (!(u > 8 && v > 8 && u < cam.image_width - 9 && v < cam.image_height - 9)) continue;
        // The marker's radius in pixels at its depth.
        const size_t marker_row = frame * rows.size() + m;
        const Eigen::Vector3d point(markers.Number(marker_row, 3), markers.Number(marker_row, 4),
                                    markers.Number(marker_row, 5));
        const double radius_px =
            performer.markers()[m].diameter_mm / 2 * cam.fx / (cam.cam_from_rig * point).z();
        const auto [centre, ring] =
            CentreAndRing(images[camera], u, v, 1.8 * radius_px + 1, 2.6 * radius_px + 2);
        // A clear margin: 8 DN is eight times the noise of a 3x3 mean in the stress preset, and
        // the retro-reflective markers return 200 DN whatever the light, 15% above even skin
        // under the stress preset's specular highlight (~170 DN).
        // The sphere head's surface normal points away from its centre (the face frame's
        // origin, head_pose's translation); markers seen within 60 degrees of it are checked.
        const Eigen::Vector3d head_centre(head_pose.Number(frame, 5), head_pose.Number(frame, 6),
                                          head_pose.Number(frame, 7));
        const double facing =
            (point - head_centre).normalized().dot((cam.CenterInRig() - point).normalized());
        if (fraction >= 0.9 && facing >= 0.5) {
          EXPECT_GT(centre - ring, std::max(8.0, 0.15 * ring))
              << "frame " << frame << " camera " << camera << " marker "
              << performer.markers()[m].name;
          ++visible_checked;
        } else if (fraction == 0) {
          // Unless another, visible marker's blob lies there.
          bool near_visible = false;
          for (size_t other : rows) {
            if (visibility.Number(other, fraction_col) > 0 &&
                std::hypot(visibility.Number(other, u_col) - u,
                           visibility.Number(other, v_col) - v) < 3 * radius_px + 2) {
              near_visible = true;
            }
          }
          if (near_visible) continue;
          EXPECT_LT(centre - ring, 4) << "frame " << frame << " camera " << camera << " marker "
                                      << performer.markers()[m].name << " is hidden";
          ++hidden_checked;
        }
      }
    }
  }
  EXPECT_GT(visible_checked, 300);
  EXPECT_GT(hidden_checked, 20);
}

TEST(FaceTakeTest, VisibilityProjectionAgreesWithOpenCv) {
  const Take& take = StressTake();
  const CsvTable visibility = ReadCsv(take.folder / "truth" / "visibility.csv");
  const CsvTable markers = ReadCsv(take.folder / "truth" / "markers.csv");
  const size_t marker_count = SpherePerformer().markers().size();
  ASSERT_EQ(markers.rows.size(), 30 * marker_count);
  ASSERT_EQ(visibility.rows.size(), 30 * marker_count * take.rig.size());
  for (int camera = 0; camera < take.rig.size(); ++camera) {
    const Camera& cam = take.rig.cameras[camera];
    cv::Mat k, dist, rvec, tvec, r;
    cv::eigen2cv(Eigen::Matrix3d(cam.K()), k);
    const std::array<double, 5> d = cam.distortion.ToArray();
    dist = cv::Mat(1, 5, CV_64F, const_cast<double*>(d.data())).clone();
    cv::eigen2cv(cam.cam_from_rig.rotation, r);
    cv::Rodrigues(r, rvec);
    cv::eigen2cv(cam.cam_from_rig.translation, tvec);
    std::vector<cv::Point3d> points;
    for (size_t row = 0; row < markers.rows.size(); ++row) {
      points.emplace_back(markers.Number(row, markers.Column("x_mm")),
                          markers.Number(row, markers.Column("y_mm")),
                          markers.Number(row, markers.Column("z_mm")));
    }
    std::vector<cv::Point2d> projected;
    cv::projectPoints(points, rvec, tvec, k, dist, projected);
    for (size_t i = 0; i < points.size(); ++i) {
      const size_t frame = i / marker_count, m = i % marker_count;
      const size_t row = (frame * take.rig.size() + camera) * marker_count + m;
      ASSERT_EQ(visibility.Integer(row, visibility.Column("camera")), camera);
      EXPECT_NEAR(visibility.Number(row, visibility.Column("u_px")), projected[i].x, 1e-6);
      EXPECT_NEAR(visibility.Number(row, visibility.Column("v_px")), projected[i].y, 1e-6);
    }
  }
}

TEST(FaceTakeTest, RigYamlEqualsTheRigRendered) {
  const Take& take = StressTake();
  for (const fs::path& path : {take.folder / "rig.yaml", take.folder / "truth" / "rig.yaml"}) {
    const Rig read = ReadRig(path);
    ASSERT_EQ(read.size(), take.rig.size());
    for (int i = 0; i < read.size(); ++i) {
      const Camera &a = read.cameras[i], &b = take.rig.cameras[i];
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.image_width, b.image_width);
      EXPECT_EQ(a.fx, b.fx);
      EXPECT_EQ(a.cx, b.cx);
      EXPECT_EQ(a.distortion.ToArray(), b.distortion.ToArray());
      EXPECT_TRUE(a.cam_from_rig.rotation == b.cam_from_rig.rotation);
      EXPECT_TRUE(a.cam_from_rig.translation == b.cam_from_rig.translation);
    }
  }
}

TEST(FaceTakeTest, StressEventsShowInTheImagesAndTruth) {
  const Take& take = StressTake();
  const CsvTable events = ReadCsv(take.folder / "truth" / "events.csv");
  std::map<std::string, int> first_frame;
  for (size_t row = 0; row < events.rows.size(); ++row) {
    first_frame.emplace(events.Text(row, 1), static_cast<int>(events.Integer(row, 0)));
  }
  ASSERT_TRUE(first_frame.count("dark_camera"));
  ASSERT_TRUE(first_frame.count("occlusion"));
  ASSERT_TRUE(first_frame.count("blink"));
  TakeReader reader(take.folder);
  // The dark camera: black (black level and noise only) while the others see the face.
  const std::vector<cv::Mat> dark = reader.ReadFrameSet(first_frame["dark_camera"] + 3);
  EXPECT_LT(cv::mean(dark[1])[0], 8);
  EXPECT_GT(cv::mean(dark[0])[0], 30);
  // The occluder hides markers that were visible just before it came.
  const CsvTable visibility = ReadCsv(take.folder / "truth" / "visibility.csv");
  auto visible_count = [&](int frame) {
    int count = 0;
    for (size_t row = 0; row < visibility.rows.size(); ++row) {
      if (visibility.Integer(row, 0) == frame && visibility.Integer(row, 1) == 0) {
        count += static_cast<int>(visibility.Integer(row, visibility.Column("visible")));
      }
    }
    return count;
  };
  const int occlusion = first_frame["occlusion"];
  EXPECT_LT(visible_count(occlusion + 6), visible_count(occlusion - 1));
  // The blink closes both eyes by the paper's rule.
  const CsvTable eyes = ReadCsv(take.folder / "truth" / "eyes.csv");
  bool closed = false;
  for (size_t row = 0; row < eyes.rows.size(); ++row) {
    closed = closed || (eyes.Text(row, eyes.Column("left_status")) == "closed" &&
                        eyes.Text(row, eyes.Column("right_status")) == "closed");
  }
  EXPECT_TRUE(closed);
  EXPECT_EQ(eyes.Text(0, eyes.Column("left_status")), "open");
}

TEST(FaceTakeTest, SameSeedGivesIdenticalFiles) {
  StandardRigOptions rig_options;
  const Rig rig = PaperRig(&rig_options);
  FaceTakeOptions options;
  options.frames = 6;
  options.show_progress = false;
  options.target_in_rig = StandardRigTargetInRig(rig, rig_options);
  std::vector<fs::path> folders;
  for (uint64_t seed : {5, 5, 6}) {
    options.seed = seed;
    folders.push_back(fs::temp_directory_path() /
                      ("facecap_face_take_test_seed_" + std::to_string(folders.size())));
    fs::remove_all(folders.back());
    WriteFaceTake(rig, SpherePerformer(), options, nullptr, folders.back());
  }
  int files = 0;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(folders[0])) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), folders[0]);
    EXPECT_TRUE(ReadBytes(entry.path()) == ReadBytes(folders[1] / relative)) << relative;
    ++files;
  }
  EXPECT_GE(files, 3 + 8);  // Three videos, rig.yaml and the truth files.
  // Another seed changes the noise, not the truth.
  EXPECT_FALSE(ReadBytes(folders[0] / "cam0.mkv") == ReadBytes(folders[2] / "cam0.mkv"));
  EXPECT_EQ(ReadBytes(folders[0] / "truth" / "markers.csv"),
            ReadBytes(folders[2] / "truth" / "markers.csv"));
}

}  // namespace
}  // namespace facecap
