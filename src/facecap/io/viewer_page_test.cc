#include "facecap/io/viewer_page.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "facecap/camera/standard_rigs.h"
#include "facecap/io/animated_glb.h"
#include "facecap/io/test_meshes.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

fs::path FreshDir() {
  const fs::path dir = fs::temp_directory_path() / ("facecap_viewer_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Markers on the cube's corners, following its pose; marker 3 goes missing half way.
MarkerTrajectories CubeMarkers(const AnimatedMesh& mesh) {
  MarkerTrajectories markers;
  markers.rate_hz = mesh.frame_rate_hz;
  for (int m = 0; m < 8; ++m) markers.labels.push_back("corner" + std::to_string(m));
  for (size_t f = 0; f < mesh.rig_from_face.size(); ++f) {
    std::vector<MarkerSample> row;
    for (int m = 0; m < 8; ++m) {
      MarkerSample sample;
      sample.position_mm = mesh.rig_from_face[f] * mesh.positions_mm[m];
      sample.valid = !(m == 3 && f >= mesh.rig_from_face.size() / 2);
      sample.status = m == 5 ? MarkerStatus::kRecovered : MarkerStatus::kMeasured;
      row.push_back(sample);
    }
    markers.samples.push_back(row);
  }
  return markers;
}

std::string ReadText(const fs::path& path) {
  std::ifstream stream(path);
  std::stringstream text;
  text << stream.rdbuf();
  return text.str();
}

TEST(ViewerPage, IsOneSelfContainedFile) {
  const fs::path dir = FreshDir();
  const AnimatedMesh mesh = testing::SmallAnimatedCube(30);
  WriteAnimatedGlb(mesh, dir / "face.glb");
  const Rig rig = MakePaperRig();
  const MarkerTrajectories markers = CubeMarkers(mesh);
  WriteViewerPage({"cube </script> test", &rig, &markers, dir / "face.glb"}, dir / "viewer.html");
  const std::string page = ReadText(dir / "viewer.html");
  for (const std::string placeholder : {"@DATA@", "@SCRIPT@", "@TITLE@"}) {
    EXPECT_EQ(page.find(placeholder), std::string::npos) << placeholder;
  }
  // No script or style from elsewhere: everything is inline.
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_NE(page.find("\"corner5\""), std::string::npos);
  // Data cannot close the script element early.
  const size_t data_start = page.find("FACECAP_VIEWER_DATA");
  EXPECT_EQ(page.find("</script> test", data_start), std::string::npos);
}

TEST(ViewerPage, AMissingFaceIsReported) {
  const fs::path dir = FreshDir();
  const Rig rig = MakePaperRig();
  const MarkerTrajectories markers = CubeMarkers(testing::SmallAnimatedCube());
  EXPECT_THROW(WriteViewerPage({"x", &rig, &markers, dir / "none.glb"}, dir / "viewer.html"),
               Error);
  EXPECT_FALSE(fs::exists(dir / "viewer.html"));
}

// Headless Chromium (scripts/install-deps.sh installs Debian's chromium and playwright-core)
// opens the page from disk: it draws, the slider and play move the face, no console error.
TEST(ViewerPage, DrawsAndAnimatesInHeadlessChromium) {
  const fs::path dir = FreshDir() / "result";
  fs::create_directories(dir);
  const AnimatedMesh mesh = testing::SmallAnimatedCube(60);
  WriteAnimatedGlb(mesh, dir / "face.glb");
  const Rig rig = MakePaperRig();
  const MarkerTrajectories markers = CubeMarkers(mesh);
  WriteViewerPage({"cube", &rig, &markers, dir / "face.glb"}, dir / "viewer.html");
  const char* source_dir = std::getenv("FACECAP_SOURCE_DIR");
  ASSERT_NE(source_dir, nullptr);
  const std::string command = "node " +
                              (fs::path(source_dir) / "web/tests/browser_test.mjs").string() + " " +
                              dir.string() + " viewer 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[512];
  while (size_t n = std::fread(buffer, 1, sizeof(buffer), pipe)) output.append(buffer, n);
  EXPECT_EQ(::pclose(pipe), 0) << output;
  EXPECT_NE(output.find("0 failed"), std::string::npos) << output;
}

}  // namespace
}  // namespace facecap
