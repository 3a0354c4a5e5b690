#pragma once

// Calibration boards (paper section 2.2: a printed pattern of known geometry seen by every
// camera). A board's corners lie in its own plane z = 0, in mm; corner ids index
// BoardCornersInBoard().
//
// Specs, as given on the command line:
//   checkerboard:COLSxROWS:SQUARE_MM               COLS x ROWS inner corners (OpenCV's
//                                                  patternSize), e.g. checkerboard:9x6:25
//   charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT     COLS x ROWS squares (OpenCV's CharucoBoard),
//                                                  e.g. charuco:8x6:30:22:DICT_4X4_50

#include <Eigen/Core>
#include <string>
#include <vector>

namespace facecap {

enum class BoardType { kCheckerboard, kCharuco };

struct BoardSpec {
  BoardType type = BoardType::kCheckerboard;
  // Inner corners for a checkerboard, squares for ChArUco (each as in OpenCV).
  int cols = 0;
  int rows = 0;
  double square_mm = 0;
  double marker_mm = 0;    // ChArUco only.
  std::string dictionary;  // ChArUco only: an OpenCV predefined dictionary, e.g. DICT_4X4_50.

  // Corners per row and per column of the corner grid.
  int CornerCols() const { return type == BoardType::kCheckerboard ? cols : cols - 1; }
  int CornerRows() const { return type == BoardType::kCheckerboard ? rows : rows - 1; }
  int CornerCount() const { return CornerCols() * CornerRows(); }
  // The spec string that ParseBoardSpec reads back.
  std::string ToString() const;
};

// Parses a spec; throws facecap::Error (kBadInput) naming `where` (e.g. "--board") and what is
// wrong. A checkerboard must have one odd and one even count of inner corners: otherwise it
// looks the same turned by 180 degrees and cameras could number its corners differently.
BoardSpec ParseBoardSpec(const std::string& spec, const std::string& where = "--board");

// Corner id -> position on the board (z = 0, mm), row by row: id = row * CornerCols() + col.
// For ChArUco these are OpenCV's chessboardCorners, so ids match interpolateCornersCharuco.
std::vector<Eigen::Vector3d> BoardCornersInBoard(const BoardSpec& spec);

// OpenCV's predefined dictionary id for a name such as "DICT_4X4_50"; -1 when unknown.
int ArucoDictionaryId(const std::string& name);

}  // namespace facecap
