#include "facecap/recon/reconstruction_csv.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "facecap/io/csv.h"

namespace facecap {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("facecap_recon_csv_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ReconstructionCsvTest, Points3dRoundTripWithSortedCameraLists) {
  FrameReconstruction frame;
  frame.views = {{2, 5}, {0, 1}, {1, 3}, {1, 0}, {0, 4}};
  frame.points.push_back({Eigen::Vector3d(1.25, -3.5, 812.0625), 0.125, 0, 3});
  frame.points.push_back({Eigen::Vector3d(-40.1, 7.7, 790.3), 0.3, 3, 2});
  const fs::path path = TempDir("points") / "points3d.csv";
  Points3dCsvWriter writer(path);
  writer.AddFrame(7, frame);
  writer.AddFrame(8, FrameReconstruction{});
  writer.Close();

  const CsvTable table = ReadCsv(path);
  EXPECT_EQ(table.header, (std::vector<std::string>{"frame", "point", "x_mm", "y_mm", "z_mm",
                                                    "cameras", "reproj_px"}));
  ASSERT_EQ(table.rows.size(), 2u);
  const std::vector<std::string> cameras = {"0;1;2", "0;1"};
  for (size_t row = 0; row < 2; ++row) {
    const ReconstructedPoint& point = frame.points[row];
    EXPECT_EQ(table.Integer(row, 0), 7);
    EXPECT_EQ(table.Integer(row, 1), static_cast<int64_t>(row));
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_EQ(table.Number(row, 2 + axis), point.position_in_rig[axis]);
    }
    EXPECT_EQ(table.Text(row, 5), cameras[row]);
    EXPECT_EQ(table.Number(row, 6), point.reprojection_rms_px);
  }
}

TEST(ReconstructionCsvTest, DetectionsHaveTheMarkerExtractionColumns) {
  std::vector<MarkerDetection> detections(2);
  detections[0] = {10.5, 20.25, 61, 0.875, 40, false};
  detections[1] = {300.125, 7.0, 13, 0.5, 12, true};
  const fs::path path = TempDir("detections") / "detections.csv";
  DetectionsCsvWriter writer(path);
  writer.AddImage(3, 1, detections);
  writer.Close();
  const CsvTable table = ReadCsv(path);
  EXPECT_EQ(table.header,
            (std::vector<std::string>{"frame", "camera", "x_px", "y_px", "area_px", "roundness"}));
  ASSERT_EQ(table.rows.size(), 2u);
  for (size_t row = 0; row < 2; ++row) {
    EXPECT_EQ(table.Integer(row, 0), 3);
    EXPECT_EQ(table.Integer(row, 1), 1);
    EXPECT_EQ(table.Number(row, 2), detections[row].x_px);
    EXPECT_EQ(table.Number(row, 3), detections[row].y_px);
    EXPECT_EQ(table.Integer(row, 4), detections[row].area_px);
    EXPECT_EQ(table.Number(row, 5), detections[row].roundness);
  }
}

TEST(ReconstructionCsvTest, NothingIsLeftWithoutClose) {
  const fs::path path = TempDir("unclosed") / "points3d.csv";
  {
    Points3dCsvWriter writer(path);
    FrameReconstruction frame;
    frame.views = {{0, 0}, {1, 0}};
    frame.points.push_back({Eigen::Vector3d(0, 0, 800), 0.1, 0, 2});
    writer.AddFrame(0, frame);
  }
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace facecap
