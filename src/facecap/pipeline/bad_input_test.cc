// Bad input through the facecap program (issue 9 item 9): each case a clear message naming what
// is wrong, exit code 3 (exit_codes.h), and no result folder left behind, staged or not.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "facecap/camera/rig_io.h"
#include "facecap/face/face_model.h"
#include "facecap/face/marker_layout.h"
#include "facecap/io/frame_source.h"
#include "facecap/io/take_folder.h"
#include "facecap/pipeline/standard_take.h"

namespace facecap {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 8;

struct CommandResult {
  int exit_code = -1;
  std::string output;
};

CommandResult RunCommand(const std::string& arguments) {
  const char* binary = std::getenv("FACECAP_BINARY");
  const std::string command = std::string(binary ? binary : "facecap") + " " + arguments + " 2>&1";
  CommandResult result;
  FILE* pipe = ::popen(command.c_str(), "r");
  char buffer[4096];
  while (size_t n = std::fread(buffer, 1, sizeof(buffer), pipe)) result.output.append(buffer, n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

class BadInputTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() /
                         ("facecap_bad_input_test_" + std::to_string(::getpid())));
    fs::create_directories(*root_);
    WriteStandardTake(DefaultFaceModel(), *root_ / "take", kFrames, /*show_progress=*/false);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  void SetUp() override {
    take_ = *root_ / ("take_" +
                      std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::copy(*root_ / "take", take_, fs::copy_options::recursive);
    out_ = take_.string() + "_result";
  }

  // Runs `facecap track` and checks the exit code, that the message holds `expected`, and that
  // no result (staged or final) is left.
  void ExpectBadInput(const std::string& expected, const std::string& out = "") {
    const std::string folder = out.empty() ? out_ : out;
    const CommandResult result =
        RunCommand("track " + take_.string() + " --out " + folder + " --no-video");
    EXPECT_EQ(result.exit_code, 3) << result.output;
    EXPECT_NE(result.output.find(expected), std::string::npos) << result.output;
    EXPECT_FALSE(fs::exists(folder)) << folder;
    for (const fs::directory_entry& entry : fs::directory_iterator(*root_)) {
      EXPECT_EQ(entry.path().filename().string().find(".partial-"), std::string::npos)
          << entry.path();
    }
  }

  static fs::path* root_;
  fs::path take_;
  std::string out_;
};

fs::path* BadInputTest::root_ = nullptr;

TEST_F(BadInputTest, TheCleanTakeTracks) {
  const CommandResult result =
      RunCommand("track " + take_.string() + " --out " + out_ + " --no-video");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(fs::is_regular_file(fs::path(out_) / "summary.json"));
}

TEST_F(BadInputTest, TruncatedVideo) {
  const fs::path video = TakeVideoPath(take_, 1);
  fs::resize_file(video, fs::file_size(video) / 2);
  ExpectBadInput("cam1.mkv");
}

TEST_F(BadInputTest, CorruptVideo) {
  const fs::path video = TakeVideoPath(take_, 2);
  std::fstream file(video, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(0);
  const std::string garbage(4096, '\x5a');
  file.write(garbage.data(), garbage.size());
  file.close();
  ExpectBadInput("cam2.mkv");
}

TEST_F(BadInputTest, MissingCameraFile) {
  fs::remove(TakeVideoPath(take_, 2));
  ExpectBadInput("cam2");
}

TEST_F(BadInputTest, RigImageSizeDoesNotMatchTheVideo) {
  Rig rig = ReadRig(take_ / "rig.yaml");
  rig.cameras[1].image_width = 800;
  rig.cameras[1].cx = 400;
  WriteRig(rig, take_ / "rig.yaml");
  ExpectBadInput("800");
}

TEST_F(BadInputTest, LayoutMarkerNotOnTheMesh) {
  MarkerLayout layout = ReadLayout(take_ / "layout.yaml");
  layout.markers[5].triangle = 10000000;
  WriteLayout(layout, take_ / "layout.yaml");
  ExpectBadInput(layout.markers[5].name);
}

TEST_F(BadInputTest, OutputFolderCannotBeWritten) {
  // A folder inside a regular file can never be created, whoever runs the test.
  ExpectBadInput("rig.yaml", (take_ / "rig.yaml" / "result").string());
}

TEST_F(BadInputTest, CamerasWithDifferentFrameCountsTrackTheCommonFrames) {
  // Camera 2 stopped early: its video is rewritten with fewer frames.
  const fs::path video = TakeVideoPath(take_, 2);
  std::vector<cv::Mat> frames;
  {
    const std::unique_ptr<FrameSource> source = OpenVideoSource(video);
    for (int f = 0; f < kFrames - 3; ++f) frames.push_back(source->Read(f));
  }
  fs::remove(video);
  {
    const std::unique_ptr<FrameSink> sink =
        OpenTakeFrameSink(take_, 2, FrameFormat::kVideo, frames[0].size(), 30);
    for (const cv::Mat& frame : frames) sink->Write(frame);
    sink->Close();
  }
  const CommandResult result =
      RunCommand("track " + take_.string() + " --out " + out_ + " --no-video");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("note:"), std::string::npos) << result.output;
  std::ifstream stream(fs::path(out_) / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(stream);
  EXPECT_EQ(summary["frames"], kFrames - 3);
  EXPECT_FALSE(summary["notes"].empty());
}

TEST_F(BadInputTest, SolveNamesUnknownLabels) {
  const fs::path markers = take_ / "markers.csv";
  {
    std::ofstream file(markers);
    file << "frame,time_s,marker,x_mm,y_mm,z_mm\n0,0,forehead_center,0,0,800\n"
            "0,0,not_a_marker,1,1,800\n0,0,another_unknown,2,2,800\n";
  }
  const CommandResult result = RunCommand("solve " + markers.string() + " --out " + out_);
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_NE(result.output.find("not_a_marker"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("another_unknown"), std::string::npos) << result.output;
  EXPECT_FALSE(fs::exists(out_));
}

TEST_F(BadInputTest, SolveNeedsThreeRigidMarkers) {
  const fs::path markers = take_ / "markers.csv";
  {
    std::ofstream file(markers);
    file << "frame,time_s,marker,x_mm,y_mm,z_mm\n0,0,forehead_center,0,0,800\n"
            "0,0,nose_bridge,1,1,800\n0,0,chin_center,2,2,800\n";
  }
  const CommandResult result = RunCommand("solve " + markers.string() + " --out " + out_);
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_NE(result.output.find("rigid"), std::string::npos) << result.output;
  EXPECT_FALSE(fs::exists(out_));
}

}  // namespace
}  // namespace facecap
