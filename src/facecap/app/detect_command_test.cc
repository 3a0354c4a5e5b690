// facecap detect and facecap bench detect, run as a user would: exit codes, the CSV written,
// parameters by flags and by a config file.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "facecap/camera/rig_io.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/detect/synthetic_markers.h"
#include "facecap/io/csv.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

struct Result {
  int exit_code;
  std::string output;
};

Result RunFacecap(const std::string& arguments, bool with_stderr = true) {
  const char* binary = std::getenv("FACECAP_BINARY");
  EXPECT_NE(binary, nullptr) << "FACECAP_BINARY is set by CTest";
  const std::string command =
      std::string(binary) + " " + arguments + (with_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer;
  while (size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

// A take of the paper's rig (three 640x480 cameras), two frames of synthetic markers each:
// 40 markers in every image.
fs::path MakeTake() {
  const fs::path take =
      fs::temp_directory_path() / ("facecap_detect_cli_" + std::to_string(::getpid()));
  fs::create_directories(take);
  WriteRig(MakePaperRig(), take / "rig.yaml");
  for (int camera = 0; camera < 3; ++camera) {
    fs::create_directories(take / ("cam" + std::to_string(camera)));
    for (int frame = 0; frame < 2; ++frame) {
      SyntheticImageOptions options;
      options.seed = 10 * camera + frame;
      const auto markers =
          ScatterSyntheticMarkers(40, 640, 480, 4.5, 25, 12, 0.2, 10 * camera + frame + 1);
      cv::imwrite((take / ("cam" + std::to_string(camera)) /
                   (std::string("00000") + std::to_string(frame) + ".png"))
                      .string(),
                  RenderSyntheticMarkers(options, markers));
    }
  }
  return take;
}

TEST(DetectCommand, WritesEveryMarkerOfEveryImage) {
  const fs::path take = MakeTake();
  const fs::path out = take / "detections.csv";
  const Result result = RunFacecap("detect " + take.string() + " --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const CsvTable table = ReadCsv(out);
  EXPECT_EQ(table.header,
            (std::vector<std::string>{"frame", "camera", "x_px", "y_px", "area_px", "roundness"}));
  ASSERT_EQ(table.rows.size(), 3u * 2u * 40u);
  std::array<int, 6> per_image{};
  for (size_t r = 0; r < table.rows.size(); ++r)
    ++per_image[table.Integer(r, table.Column("frame")) * 3 +
                table.Integer(r, table.Column("camera"))];
  for (int count : per_image) EXPECT_EQ(count, 40);
  EXPECT_NE(result.output.find("240 markers in 6 images"), std::string::npos) << result.output;
}

TEST(DetectCommand, ParametersByFlagAndByConfigFile) {
  const fs::path take = MakeTake();
  const fs::path out = take / "few.csv";
  // An area bound no marker meets, by flag: nothing detected.
  ASSERT_EQ(
      RunFacecap("detect " + take.string() + " --frames 1 --min-area 1000 --out " + out.string())
          .exit_code,
      0);
  EXPECT_TRUE(ReadCsv(out).rows.empty());
  // The same by a JSON config file, and by a TOML one; a flag given too wins over the file.
  const fs::path json = take / "detect.json";
  std::ofstream(json) << R"({"min-area": 1000, "polarity": "bright"})";
  ASSERT_EQ(RunFacecap("detect " + take.string() + " --frames 1 --config " + json.string() +
                       " --out " + out.string())
                .exit_code,
            0);
  EXPECT_TRUE(ReadCsv(out).rows.empty());
  const fs::path toml = take / "detect.toml";
  std::ofstream(toml) << "min-area = 1000\n";
  ASSERT_EQ(RunFacecap("detect " + take.string() + " --frames 1 --config " + toml.string() +
                       " --out " + out.string())
                .exit_code,
            0);
  EXPECT_TRUE(ReadCsv(out).rows.empty());
  ASSERT_EQ(RunFacecap("detect " + take.string() + " --frames 1 --config " + json.string() +
                       " --min-area 12 --out " + out.string())
                .exit_code,
            0);
  EXPECT_EQ(ReadCsv(out).rows.size(), 3u * 40u);
  // Dark polarity finds none of these bright markers.
  ASSERT_EQ(
      RunFacecap("detect " + take.string() + " --frames 1 --polarity dark --out " + out.string())
          .exit_code,
      0);
  EXPECT_TRUE(ReadCsv(out).rows.empty());
}

TEST(DetectCommand, BadInputExitsThreeAndWritesNothing) {
  const fs::path take = MakeTake();
  const fs::path out = take / "bad.csv";
  Result result = RunFacecap("detect " + (take / "missing").string() + " --out " + out.string());
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_FALSE(fs::exists(out));
  result =
      RunFacecap("detect " + take.string() + " --min-area 50 --max-area 10 --out " + out.string());
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_NE(result.output.find("max_area_px"), std::string::npos) << result.output;
  EXPECT_FALSE(fs::exists(out));
  const fs::path broken = take / "broken.json";
  std::ofstream(broken) << "{\"min-area\": ";
  result = RunFacecap("detect " + take.string() + " --config " + broken.string() + " --out " +
                      out.string());
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunFacecap("detect " + take.string() + " --polarity grey").exit_code, 2);
}

TEST(BenchCommand, DetectPrintsOneJsonObjectWithEveryFigure) {
  const Result result = RunFacecap("bench detect --batch-seconds 0.01", false);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json json = nlohmann::json::parse(result.output);
  for (const std::string suffix : {"", "_1080p"}) {
    for (const std::string key : {"ours_ms", "window_ms", "baseline_ms", "simpleblob_ms",
                                  "ours_over_baseline", "window_over_baseline"}) {
      ASSERT_TRUE(json.contains(key + suffix)) << key + suffix;
      EXPECT_GT(json[key + suffix].get<double>(), 0) << key + suffix;
    }
    EXPECT_NEAR(json["ours_over_baseline" + suffix].get<double>(),
                json["ours_ms" + suffix].get<double>() / json["baseline_ms" + suffix].get<double>(),
                1e-9);
    EXPECT_NEAR(json["markers_per_image" + suffix].get<double>(), 60, 1) << suffix;
  }
}

}  // namespace
}  // namespace facecap
