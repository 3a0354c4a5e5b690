// End to end through the facecap program: a short standard take simulated here, tracked by
// `facecap track`, and every output checked against the take's truth/ (issue 9 items 3-4, 7),
// the C3D read back, face.glb through the Khronos validator and the pages through the browser
// test (issue 10).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "facecap/face/face_model.h"
#include "facecap/geometry/rotation.h"
#include "facecap/io/c3d.h"
#include "facecap/io/csv.h"
#include "facecap/pipeline/standard_take.h"

namespace facecap {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 30;

std::string Binary() {
  const char* binary = std::getenv("FACECAP_BINARY");
  return binary ? binary : "facecap";
}

int RunCommand(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class TrackCommandTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("facecap_track_test_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    WriteStandardTake(DefaultFaceModel(), *dir_ / "take", kFrames, /*show_progress=*/false);
    exit_code_ = RunCommand(Binary() + " track " + (*dir_ / "take").string() + " --out " +
                            (*dir_ / "result").string() + " --debug");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path Take() { return *dir_ / "take"; }
  static fs::path Result() { return *dir_ / "result"; }

  static fs::path* dir_;
  static int exit_code_;
};

fs::path* TrackCommandTest::dir_ = nullptr;
int TrackCommandTest::exit_code_ = -1;

using Key = std::pair<int64_t, std::string>;

std::map<Key, Eigen::Vector3d> MarkerPositions(const fs::path& path) {
  const CsvTable table = ReadCsv(path);
  std::map<Key, Eigen::Vector3d> positions;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    positions[{table.Integer(r, table.Column("frame")), table.Text(r, table.Column("marker"))}] = {
        table.Number(r, table.Column("x_mm")), table.Number(r, table.Column("y_mm")),
        table.Number(r, table.Column("z_mm"))};
  }
  return positions;
}

TEST_F(TrackCommandTest, WritesEveryOutput) {
  ASSERT_EQ(exit_code_, 0);
  for (const char* name :
       {"markers.csv", "markers.c3d", "markers.trc", "head_pose.csv", "muscles.csv", "eyes.csv",
        "frames.csv", "summary.json", "face.glb", "face.mp4", "report.html", "viewer.html"}) {
    EXPECT_TRUE(fs::is_regular_file(Result() / name)) << name;
    EXPECT_GT(fs::file_size(Result() / name), 0u) << name;
  }
  // Nothing staged is left beside the result.
  for (const fs::directory_entry& entry : fs::directory_iterator(*dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".result.partial"), std::string::npos);
  }
  std::ifstream stream(Result() / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(stream);
  EXPECT_EQ(summary["frames"], kFrames);
  EXPECT_LT(summary["discarded_frames"].get<int>(), kFrames / 2);
  EXPECT_TRUE(summary["cases"].contains("1"));
  EXPECT_TRUE(summary["recoveries"].contains("eye"));
  EXPECT_TRUE(summary.contains("errors"));
  // Truth's columns, in truth's order, plus the case and the fit residual.
  const CsvTable muscles = ReadCsv(Result() / "muscles.csv");
  const CsvTable truth_muscles = ReadCsv(Take() / "truth" / "muscles.csv");
  ASSERT_GE(muscles.header.size(), truth_muscles.header.size());
  for (size_t c = 0; c < truth_muscles.header.size(); ++c) {
    EXPECT_EQ(muscles.header[c], truth_muscles.header[c]);
  }
  const CsvTable pose = ReadCsv(Result() / "head_pose.csv");
  EXPECT_TRUE(pose.HasColumn("case"));
  const CsvTable frames = ReadCsv(Result() / "frames.csv");
  EXPECT_EQ(frames.rows.size(), static_cast<size_t>(kFrames));
  EXPECT_TRUE(frames.HasColumn("detections_cam0") || frames.header.size() >= 9);
}

// --debug's tables (issue 7 item 4) tell the same story as frames.csv: as many detections per
// camera and points per frame, each point seen by two or more of the rig's cameras, and the
// frame's reprojection RMS over its points.
TEST_F(TrackCommandTest, DebugTablesAgreeWithFramesCsv) {
  ASSERT_EQ(exit_code_, 0);
  const CsvTable frames = ReadCsv(Result() / "frames.csv");
  const CsvTable detections = ReadCsv(Result() / "detections.csv");
  const CsvTable points = ReadCsv(Result() / "points3d.csv");
  EXPECT_EQ(detections.header,
            (std::vector<std::string>{"frame", "camera", "x_px", "y_px", "area_px", "roundness"}));
  EXPECT_EQ(points.header, (std::vector<std::string>{"frame", "point", "x_mm", "y_mm", "z_mm",
                                                     "cameras", "reproj_px"}));
  constexpr int kCameras = 3;
  std::map<std::pair<int64_t, int64_t>, int> detections_per_image;
  for (size_t r = 0; r < detections.rows.size(); ++r) {
    const int64_t camera = detections.Integer(r, detections.Column("camera"));
    ASSERT_GE(camera, 0);
    ASSERT_LT(camera, kCameras);
    EXPECT_GE(detections.Integer(r, detections.Column("area_px")), 5);
    const double roundness = detections.Number(r, detections.Column("roundness"));
    EXPECT_GT(roundness, 0);
    EXPECT_LE(roundness, 1);
    ++detections_per_image[{detections.Integer(r, detections.Column("frame")), camera}];
  }
  std::map<int64_t, int> points_per_frame;
  std::map<int64_t, double> squares_per_frame;
  for (size_t r = 0; r < points.rows.size(); ++r) {
    const int64_t frame = points.Integer(r, points.Column("frame"));
    const std::string& cameras = points.Text(r, points.Column("cameras"));
    // "0;2", "0;1;2": increasing camera indices, at least two.
    std::vector<int> list;
    std::stringstream stream(cameras);
    for (std::string item; std::getline(stream, item, ';');) list.push_back(std::stoi(item));
    EXPECT_GE(list.size(), 2u) << "frame " << frame << ": " << cameras;
    EXPECT_TRUE(std::is_sorted(list.begin(), list.end())) << cameras;
    EXPECT_LT(list.back(), kCameras) << cameras;
    const double reprojection_px = points.Number(r, points.Column("reproj_px"));
    EXPECT_EQ(points.Integer(r, points.Column("point")), points_per_frame[frame]);
    ++points_per_frame[frame];
    squares_per_frame[frame] += reprojection_px * reprojection_px;
  }
  for (size_t r = 0; r < frames.rows.size(); ++r) {
    const int64_t frame = frames.Integer(r, frames.Column("frame"));
    for (int c = 0; c < kCameras; ++c) {
      const int found = detections_per_image[{frame, c}];
      EXPECT_EQ(found, frames.Integer(r, frames.Column("detections_cam" + std::to_string(c))))
          << "frame " << frame << " camera " << c;
    }
    const int count = points_per_frame[frame];
    ASSERT_EQ(count, frames.Integer(r, frames.Column("points3d"))) << "frame " << frame;
    if (count > 0) {
      EXPECT_NEAR(std::sqrt(squares_per_frame[frame] / count),
                  frames.Number(r, frames.Column("reproj_rms_px")), 1e-9)
          << "frame " << frame;
    }
  }
}

TEST_F(TrackCommandTest, MarkersAgreeWithTruth) {
  ASSERT_EQ(exit_code_, 0);
  const auto result = MarkerPositions(Result() / "markers.csv");
  const auto truth = MarkerPositions(Take() / "truth" / "markers.csv");
  ASSERT_GT(result.size(), static_cast<size_t>(kFrames * 20));
  double sum_squares = 0, max_error = 0;
  for (const auto& [key, position] : result) {
    const auto it = truth.find(key);
    ASSERT_NE(it, truth.end()) << key.second;
    const double error = (position - it->second).norm();
    sum_squares += error * error;
    max_error = std::max(max_error, error);
  }
  const double rms = std::sqrt(sum_squares / result.size());
  // Bounds of what tracking reaches on the standard take today (issue 9 asks for more: the
  // initial stage and the cases lose markers the side cameras see alone).
  EXPECT_LT(rms, 2.0);
  EXPECT_LT(max_error, 10.0);

  // The evaluation command's figure is the same RMS.
  ASSERT_EQ(
      RunCommand(Binary() + " evaluate " + Result().string() + " " + (Take() / "truth").string()),
      0);
  std::ifstream stream(Result() / "evaluation.json");
  const nlohmann::json evaluation = nlohmann::json::parse(stream);
  EXPECT_NEAR(evaluation["markers"]["rms_mm"].get<double>(), rms, 1e-9);
  EXPECT_GT(evaluation["labels"]["accuracy"].get<double>(), 0.8);
}

TEST_F(TrackCommandTest, PoseAndMusclesAgreeWithTruth) {
  ASSERT_EQ(exit_code_, 0);
  const CsvTable pose = ReadCsv(Result() / "head_pose.csv");
  const CsvTable truth = ReadCsv(Take() / "truth" / "head_pose.csv");
  std::map<int64_t, size_t> truth_row;
  for (size_t r = 0; r < truth.rows.size(); ++r) truth_row[truth.Integer(r, 0)] = r;
  ASSERT_GE(pose.rows.size(), static_cast<size_t>(kFrames / 2));
  for (size_t r = 0; r < pose.rows.size(); ++r) {
    const size_t t = truth_row.at(pose.Integer(r, pose.Column("frame")));
    const auto rotation = [](const CsvTable& table, size_t row) {
      return RotationVectorToMatrix({table.Number(row, table.Column("rx")),
                                     table.Number(row, table.Column("ry")),
                                     table.Number(row, table.Column("rz"))});
    };
    const double angle_deg =
        Eigen::AngleAxisd(rotation(pose, r).transpose() * rotation(truth, t)).angle() * 180 / M_PI;
    EXPECT_LT(angle_deg, 1.5) << "frame " << r;
    for (const char* column : {"tx_mm", "ty_mm", "tz_mm"}) {
      EXPECT_NEAR(pose.Number(r, pose.Column(column)), truth.Number(t, truth.Column(column)), 2.0)
          << column << " frame " << r;
    }
  }
  const CsvTable muscles = ReadCsv(Result() / "muscles.csv");
  const CsvTable truth_muscles = ReadCsv(Take() / "truth" / "muscles.csv");
  double sum_squares = 0;
  int count = 0, values = 0;
  for (size_t r = 0; r < muscles.rows.size(); ++r) {
    const size_t t = static_cast<size_t>(muscles.Integer(r, 0));
    for (size_t c = 2; c < truth_muscles.header.size(); ++c) {
      const std::string& name = truth_muscles.header[c];
      if (name == "mouth_open" || name.rfind("eyelid_", 0) == 0) continue;
      ++values;
      const double value = muscles.Number(r, muscles.Column(name));
      if (!std::isfinite(value)) continue;  // Unknown: no marker in view determines it.
      const double error = value - truth_muscles.Number(t, static_cast<int>(c));
      sum_squares += error * error;
      ++count;
    }
  }
  ASSERT_GT(count, 0);
  EXPECT_GT(count, 0.7 * values) << "most contractions are determined";
  EXPECT_LT(std::sqrt(sum_squares / count), 0.15);
  std::cout << "muscle RMS " << std::sqrt(sum_squares / count) << " over " << count << " of "
            << values << " values\n";
}

TEST_F(TrackCommandTest, C3dReadsBackAsTheCsv) {
  ASSERT_EQ(exit_code_, 0);
  const MarkerTrajectories c3d = ReadC3d(Result() / "markers.c3d");
  EXPECT_EQ(c3d.frame_count(), kFrames);
  const auto csv = MarkerPositions(Result() / "markers.csv");
  size_t valid = 0;
  for (int f = 0; f < c3d.frame_count(); ++f) {
    for (int m = 0; m < c3d.marker_count(); ++m) {
      const MarkerSample& sample = c3d.samples[f][m];
      const auto it = csv.find({f, c3d.labels[m]});
      EXPECT_EQ(sample.valid, it != csv.end()) << c3d.labels[m] << " frame " << f;
      if (!sample.valid || it == csv.end()) continue;
      ++valid;
      EXPECT_LT((sample.position_mm - it->second).norm(), 1e-3);  // C3D holds 32-bit floats.
    }
  }
  EXPECT_EQ(valid, csv.size());
}

TEST_F(TrackCommandTest, SolveFromTheTrackedMarkersMatchesTruth) {
  ASSERT_EQ(exit_code_, 0);
  const fs::path solved = *dir_ / "solved";
  ASSERT_EQ(RunCommand(Binary() + " solve " + (Result() / "markers.c3d").string() + " --out " +
                       solved.string()),
            0);
  for (const char* name :
       {"head_pose.csv", "muscles.csv", "eyes.csv", "summary.json", "face.glb", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(solved / name)) << name;
  }
  const fs::path evaluation = *dir_ / "solved_evaluation.json";
  ASSERT_EQ(RunCommand(Binary() + " evaluate " + solved.string() + " " +
                       (Take() / "truth").string() + " --json " + evaluation.string()),
            0);
  std::ifstream stream(evaluation);
  const nlohmann::json errors = nlohmann::json::parse(stream);
  EXPECT_GT(errors["pose"]["frames"].get<int>(), kFrames / 2);
  EXPECT_LT(errors["pose"]["rotation_rms_deg"].get<double>(), 1.5);
  EXPECT_LT(errors["muscles"]["rms"].get<double>(), 0.25);
}

TEST_F(TrackCommandTest, GlbPassesTheKhronosValidator) {
  ASSERT_EQ(exit_code_, 0);
  const char* source = std::getenv("FACECAP_SOURCE_DIR");
  ASSERT_NE(source, nullptr);
  const fs::path web = fs::path(source) / "web";
  if (!fs::is_directory(web / "node_modules" / "gltf-validator") ||
      RunCommand("node --version") != 0) {
    GTEST_SKIP() << "node or web/node_modules missing (npm ci in web/)";
  }
  EXPECT_EQ(RunCommand("node " + (web / "tools" / "validate-gltf.mjs").string() + " " +
                       (Result() / "face.glb").string()),
            0);
}

TEST_F(TrackCommandTest, PagesDrawInTheBrowser) {
  ASSERT_EQ(exit_code_, 0);
  const char* source = std::getenv("FACECAP_SOURCE_DIR");
  ASSERT_NE(source, nullptr);
  const fs::path web = fs::path(source) / "web";
  // scripts/install-deps.sh installs both; without them this test fails rather than skips.
  ASSERT_TRUE(fs::is_directory(web / "node_modules" / "playwright-core"));
  ASSERT_TRUE(fs::exists("/usr/bin/chromium"));
  const std::string command =
      "node " + (web / "tests" / "browser_test.mjs").string() + " " + Result().string() + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[512];
  while (size_t n = std::fread(buffer, 1, sizeof(buffer), pipe)) output.append(buffer, n);
  EXPECT_EQ(::pclose(pipe), 0) << output;
  EXPECT_NE(output.find(" 0 failed"), std::string::npos) << output;
}

}  // namespace
}  // namespace facecap
