#include "facecap/io/report_page.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "facecap/io/csv.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

// A result folder with every table the report plots, and a truth/ folder slightly different.
void WriteExampleTables(const fs::path& dir, double offset, bool with_diagnostics) {
  fs::create_directories(dir);
  const int frames = 90;
  const std::vector<std::string> muscles = {"zygomatic_major_left", "zygomatic_major_right",
                                            "mouth_open"};
  CsvWriter pose(dir / "head_pose.csv",
                 {"frame", "time_s", "rx", "ry", "rz", "tx_mm", "ty_mm", "tz_mm", "case"});
  std::vector<std::string> muscle_header = {"frame", "time_s"};
  muscle_header.insert(muscle_header.end(), muscles.begin(), muscles.end());
  CsvWriter contractions(dir / "muscles.csv", muscle_header);
  CsvWriter eyes(dir / "eyes.csv",
                 {"frame", "time_s", "left_status", "right_status", "left_ratio", "right_ratio"});
  CsvWriter markers(dir / "markers.csv",
                    {"frame", "time_s", "marker", "x_mm", "y_mm", "z_mm", "status"});
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    pose.AddRow({f, t, 0.01 * std::sin(t), 0.3 * std::sin(2 * t) + offset, 0.0, 10 * t, 0.0, 800.0,
                 f == 40 ? 2 : 1});
    contractions.AddRow({f, t, 0.5 + 0.5 * std::sin(t) + offset, 0.4 * std::cos(t),
                         std::max(0.0, std::sin(3 * t))});
    const double ratio = f > 50 && f < 55 ? 0.3 : 1.0;
    eyes.AddRow({f, t, ratio < 0.6 ? "closed" : "open", "open", ratio, 1.0 - offset});
    for (const std::string name : {"nose_tip", "chin"}) {
      markers.AddRow({f, t, name, 10 * std::sin(t) + offset, name == "chin" ? 60.0 : 0.0, 800.0,
                      f == 60 && name == "chin" ? "" : "measured"});
    }
  }
  pose.Close();
  contractions.Close();
  eyes.Close();
  markers.Close();
  if (with_diagnostics) {
    CsvWriter diagnostics(dir / "frames.csv",
                          {"frame", "time_s", "detections_cam0", "detections_cam1",
                           "detections_cam2", "points3d", "reproj_rms_px"});
    for (int f = 0; f < frames; ++f) {
      diagnostics.AddRow({f, f / 30.0, 50 - f % 3, 49, 48, 48, 0.1 + 0.01 * (f % 7)});
    }
    diagnostics.Close();
    std::ofstream(dir / "summary.json") << R"({"frames": 90, "discarded_frames": 0,
      "cases": {"1": 89, "2": 1, "3": 0}, "recoveries": {"eye": 2, "mouth": 1}})";
  }
}

std::string ReadText(const fs::path& path) {
  std::ifstream stream(path);
  std::stringstream text;
  text << stream.rdbuf();
  return text.str();
}

fs::path ExampleResult() {
  const fs::path dir = fs::temp_directory_path() / ("facecap_report_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  WriteExampleTables(dir / "result", 0.0, true);
  WriteExampleTables(dir / "take" / "truth", 0.01, false);
  return dir;
}

TEST(ReportPage, EmbedsEveryTableAndTheTruth) {
  const fs::path dir = ExampleResult();
  const fs::path path = WriteReportPage({"example", dir / "result", dir / "take" / "truth", {}});
  EXPECT_EQ(path, dir / "result" / "report.html");
  const std::string page = ReadText(path);
  for (const std::string placeholder : {"@DATA@", "@SCRIPT@", "@TITLE@"}) {
    EXPECT_EQ(page.find(placeholder), std::string::npos) << placeholder;
  }
  for (const std::string table : {"frames.csv", "head_pose.csv", "muscles.csv", "eyes.csv",
                                  "markers.csv", "zygomatic_major_left", "discarded_frames"}) {
    EXPECT_NE(page.find("\"" + table + "\""), std::string::npos) << table;
  }
  EXPECT_EQ(page.find("<script src"), std::string::npos);
}

// Headless Chromium draws every plot of the report with no console error.
TEST(ReportPage, DrawsInHeadlessChromium) {
  const fs::path dir = ExampleResult();
  WriteReportPage({"example", dir / "result", dir / "take" / "truth", {}});
  const char* source_dir = std::getenv("FACECAP_SOURCE_DIR");
  ASSERT_NE(source_dir, nullptr);
  const std::string command = "node " +
                              (fs::path(source_dir) / "web/tests/browser_test.mjs").string() + " " +
                              (dir / "result").string() + " report 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[512];
  while (size_t n = std::fread(buffer, 1, sizeof(buffer), pipe)) output.append(buffer, n);
  EXPECT_EQ(::pclose(pipe), 0) << output;
  EXPECT_NE(output.find(" 0 failed"), std::string::npos) << output;
}

}  // namespace
}  // namespace facecap
