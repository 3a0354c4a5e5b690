// Runs the real facecap binary, as a user would, and checks exit codes and messages.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "facecap/camera/rig_io.h"
#include "facecap/camera/standard_rigs.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

struct Result {
  int exit_code;
  std::string output;  // stdout and stderr together.
};

Result RunFacecap(const std::string& arguments) {
  const char* binary = std::getenv("FACECAP_BINARY");
  EXPECT_NE(binary, nullptr) << "FACECAP_BINARY is set by CTest";
  const std::string command = std::string(binary) + " " + arguments + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer;
  while (size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

fs::path TestDir() {
  const fs::path dir = fs::temp_directory_path() / ("facecap_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

TEST(Cli, RigCheckPrintsCamerasBaselinesAndAngles) {
  const fs::path path = TestDir() / "rig.yaml";
  WriteRig(MakePaperRig(), path);
  const Result result = RunFacecap("rig check " + path.string());
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("3 cameras"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("cam0-cam1  baseline 400.00 mm"), std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("axis angle"), std::string::npos);
}

TEST(Cli, RigCheckOnABadFileExitsThreeNamingCameraAndField) {
  Rig rig = MakePaperRig();
  const fs::path path = TestDir() / "bad_rig.yaml";
  WriteRig(rig, path);
  // Break camera 1's width in the text of the file.
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t second = text.find("image_width", text.find("cam1"));
  ASSERT_NE(second, std::string::npos);
  text.replace(second, std::string("image_width: 640").size(), "image_width: 0");
  std::ofstream(path) << text;
  const Result result = RunFacecap("rig check " + path.string());
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_NE(result.output.find("camera 1 'cam1'"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("'image_width'"), std::string::npos) << result.output;
}

TEST(Cli, ExitCodesForUsageHelpAndVersion) {
  EXPECT_EQ(RunFacecap("rig check").exit_code, 2);
  EXPECT_EQ(RunFacecap("--no-such-flag").exit_code, 2);
  EXPECT_EQ(RunFacecap("").exit_code, 2);
  const Result help = RunFacecap("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("3 bad input data"), std::string::npos) << help.output;
  const Result version = RunFacecap("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.output.find("facecap "), std::string::npos);
  EXPECT_EQ(RunFacecap("rig check --help").exit_code, 0);
}

TEST(Cli, AMissingRigFileIsBadInput) {
  const Result result = RunFacecap("rig check " + (TestDir() / "nope.yaml").string());
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_NE(result.output.find("no such rig file"), std::string::npos) << result.output;
}

TEST(Cli, FaceInfoPrintsGroupsAndConditionNumber) {
  const Result result = RunFacecap("face info");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("eye_left: 4"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("mouth: 6"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("condition number"), std::string::npos) << result.output;
}

TEST(Cli, FaceExportWritesAnObjAndRejectsUnknownExpressions) {
  const fs::path path = TestDir() / "smile.obj";
  const Result result = RunFacecap("face export --expression happiness --out " + path.string());
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(fs::exists(path));
  const Result bad = RunFacecap("face export --expression grin --out " + path.string() + "x");
  EXPECT_EQ(bad.exit_code, 3) << bad.output;
  EXPECT_NE(bad.output.find("grin"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(path.string() + "x"));
}

}  // namespace
}  // namespace facecap
