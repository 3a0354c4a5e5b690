#include "facecap/io/trc.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace facecap {
namespace {

std::vector<std::string> SplitTabs(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, '\t')) fields.push_back(field);
  if (!line.empty() && line.back() == '\t') fields.push_back("");
  return fields;
}

TEST(Trc, HeaderAndRowsFollowOpenSimsLayout) {
  MarkerTrajectories trajectories;
  trajectories.rate_hz = 30;
  trajectories.labels = {"nose", "chin"};
  trajectories.samples = {
      {{Eigen::Vector3d(1, 2, 3), true, 0.1}, {Eigen::Vector3d(4, 5, 6), true, 0.1}},
      {{Eigen::Vector3d(1.5, 2, 3), true, 0.1}, {Eigen::Vector3d::Zero(), false, 0}},
  };
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("facecap_trc_" + std::to_string(::getpid()) + ".trc");
  WriteTrc(trajectories, path);
  std::ifstream stream(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 8u);
  EXPECT_EQ(SplitTabs(lines[0])[0], "PathFileType");
  EXPECT_EQ(SplitTabs(lines[0])[1], "4");
  const std::vector<std::string> values = SplitTabs(lines[2]);
  EXPECT_EQ(values[2], "2");   // NumFrames.
  EXPECT_EQ(values[3], "2");   // NumMarkers.
  EXPECT_EQ(values[4], "mm");  // Units.
  const std::vector<std::string> names = SplitTabs(lines[3]);
  EXPECT_EQ(names[0], "Frame#");
  EXPECT_EQ(names[2], "nose");
  EXPECT_EQ(names[5], "chin");  // Each label spans its X, Y and Z columns.
  EXPECT_EQ(SplitTabs(lines[4])[5], "X2");
  EXPECT_TRUE(lines[5].empty());
  const std::vector<std::string> first = SplitTabs(lines[6]);
  EXPECT_EQ(first[0], "1");
  EXPECT_DOUBLE_EQ(std::stod(first[1]), 0.0);
  EXPECT_DOUBLE_EQ(std::stod(first[7]), 6.0);
  const std::vector<std::string> second = SplitTabs(lines[7]);
  EXPECT_NEAR(std::stod(second[1]), 1.0 / 30, 1e-6);
  EXPECT_DOUBLE_EQ(std::stod(second[2]), 1.5);
  ASSERT_EQ(second.size(), 8u);  // The missing marker's three fields are present and empty.
  EXPECT_TRUE(second[5].empty() && second[6].empty() && second[7].empty());
}

}  // namespace
}  // namespace facecap
