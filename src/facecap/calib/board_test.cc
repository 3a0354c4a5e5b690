#include "facecap/calib/board.h"

#include <gtest/gtest.h>

#include <opencv2/aruco/charuco.hpp>

#include "facecap/util/error.h"

namespace facecap {
namespace {

TEST(BoardTest, ParsesCheckerboard) {
  const BoardSpec board = ParseBoardSpec("checkerboard:9x6:25");
  EXPECT_EQ(board.type, BoardType::kCheckerboard);
  EXPECT_EQ(board.cols, 9);
  EXPECT_EQ(board.rows, 6);
  EXPECT_DOUBLE_EQ(board.square_mm, 25);
  EXPECT_EQ(board.CornerCount(), 54);
  EXPECT_EQ(board.ToString(), "checkerboard:9x6:25");
  EXPECT_EQ(ParseBoardSpec(board.ToString()).CornerCount(), 54);
}

TEST(BoardTest, ParsesCharuco) {
  const BoardSpec board = ParseBoardSpec("charuco:8x6:30.5:22:DICT_5X5_100");
  EXPECT_EQ(board.type, BoardType::kCharuco);
  EXPECT_EQ(board.CornerCols(), 7);
  EXPECT_EQ(board.CornerRows(), 5);
  EXPECT_DOUBLE_EQ(board.square_mm, 30.5);
  EXPECT_DOUBLE_EQ(board.marker_mm, 22);
  EXPECT_EQ(board.dictionary, "DICT_5X5_100");
  EXPECT_EQ(board.ToString(), "charuco:8x6:30.5:22:DICT_5X5_100");
}

TEST(BoardTest, RejectsBadSpecsSayingWhy) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"chess:9x6:25", "cannot read board spec"},
      {"checkerboard:9*6:25", "cannot read the board size"},
      {"checkerboard:9x6:-1", "square size"},
      {"checkerboard:9x6", "cannot read board spec"},
      {"checkerboard:2x5:25", "at least 3x3"},
      {"checkerboard:8x6:25", "180 degrees"},
      {"charuco:8x6:30:30:DICT_4X4_50", "marker size"},
      {"charuco:8x6:30:20:DICT_9X9_1", "unknown ArUco dictionary"},
      {"charuco:20x20:30:20:DICT_4X4_50", "has only 50"},
  };
  for (const auto& [spec, expected] : cases) {
    try {
      ParseBoardSpec(spec);
      ADD_FAILURE() << spec << " was accepted";
    } catch (const Error& error) {
      EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
      EXPECT_NE(std::string(error.what()).find(expected), std::string::npos)
          << spec << ": " << error.what();
      EXPECT_NE(std::string(error.what()).find("--board"), std::string::npos) << error.what();
    }
  }
}

TEST(BoardTest, CheckerboardCornersRowByRow) {
  const std::vector<Eigen::Vector3d> corners =
      BoardCornersInBoard(ParseBoardSpec("checkerboard:9x6:25"));
  ASSERT_EQ(corners.size(), 54u);
  EXPECT_EQ(corners[0], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(corners[1], Eigen::Vector3d(25, 0, 0));
  EXPECT_EQ(corners[9], Eigen::Vector3d(0, 25, 0));
  EXPECT_EQ(corners[53], Eigen::Vector3d(200, 125, 0));
}

TEST(BoardTest, CharucoCornersMatchOpenCv) {
  const BoardSpec spec = ParseBoardSpec("charuco:7x5:30:22:DICT_4X4_50");
  const std::vector<Eigen::Vector3d> corners = BoardCornersInBoard(spec);
  const cv::Ptr<cv::aruco::CharucoBoard> board = cv::aruco::CharucoBoard::create(
      7, 5, 30, 22, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50));
  ASSERT_EQ(corners.size(), board->chessboardCorners.size());
  for (size_t id = 0; id < corners.size(); ++id) {
    const cv::Point3f& expected = board->chessboardCorners[id];
    EXPECT_NEAR(corners[id].x(), expected.x, 1e-4) << id;
    EXPECT_NEAR(corners[id].y(), expected.y, 1e-4) << id;
    EXPECT_NEAR(corners[id].z(), expected.z, 1e-4) << id;
  }
}

}  // namespace
}  // namespace facecap
