#include "facecap/calib/board.h"

#include <array>
#include <charconv>
#include <opencv2/aruco/dictionary.hpp>
#include <sstream>
#include <utility>

#include "facecap/util/error.h"

namespace facecap {
namespace {

constexpr std::array<std::pair<const char*, int>, 21> kDictionaries = {{
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
    {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
    {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
    {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
}};

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

bool ParseInt(const std::string& text, int* value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

bool ParseDouble(const std::string& text, double* value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

}  // namespace

std::string BoardSpec::ToString() const {
  std::ostringstream out;
  out << (type == BoardType::kCheckerboard ? "checkerboard:" : "charuco:") << cols << 'x' << rows
      << ':' << square_mm;
  if (type == BoardType::kCharuco) out << ':' << marker_mm << ':' << dictionary;
  return out.str();
}

int ArucoDictionaryId(const std::string& name) {
  for (const auto& [dictionary_name, id] : kDictionaries) {
    if (name == dictionary_name) return id;
  }
  return -1;
}

BoardSpec ParseBoardSpec(const std::string& spec, const std::string& where) {
  const std::string usage =
      "use checkerboard:COLSxROWS:SQUARE_MM (inner corners) or "
      "charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICTIONARY (squares), e.g. checkerboard:9x6:25";
  const std::vector<std::string> fields = Split(spec, ':');
  BoardSpec board;
  if (fields.size() == 3 && fields[0] == "checkerboard") {
    board.type = BoardType::kCheckerboard;
  } else if (fields.size() == 5 && fields[0] == "charuco") {
    board.type = BoardType::kCharuco;
  } else {
    throw BadInput(where, "cannot read board spec '" + spec + "'", usage);
  }
  const std::vector<std::string> size = Split(fields[1], 'x');
  if (size.size() != 2 || !ParseInt(size[0], &board.cols) || !ParseInt(size[1], &board.rows)) {
    throw BadInput(where, "cannot read the board size '" + fields[1] + "' of '" + spec + "'",
                   usage);
  }
  if (!ParseDouble(fields[2], &board.square_mm) || !(board.square_mm > 0)) {
    throw BadInput(where, "the square size '" + fields[2] + "' must be a number > 0 (mm)", usage);
  }
  if (board.type == BoardType::kCheckerboard) {
    if (board.cols < 3 || board.rows < 3) {
      throw BadInput(where,
                     "a checkerboard needs at least 3x3 inner corners (got '" + fields[1] + "')");
    }
    if (board.cols % 2 == board.rows % 2) {
      throw BadInput(where,
                     "a checkerboard of " + fields[1] +
                         " inner corners looks the same turned by 180 degrees, so cameras may "
                         "number its corners differently",
                     "use one odd and one even count of inner corners, e.g. 9x6");
    }
    return board;
  }
  if (board.cols < 3 || board.rows < 3) {
    throw BadInput(where, "a ChArUco board needs at least 3x3 squares (got '" + fields[1] + "')");
  }
  if (!ParseDouble(fields[3], &board.marker_mm) || !(board.marker_mm > 0) ||
      !(board.marker_mm < board.square_mm)) {
    throw BadInput(where, "the marker size '" + fields[3] + "' must be > 0 and < the square size",
                   usage);
  }
  board.dictionary = fields[4];
  const int dictionary_id = ArucoDictionaryId(board.dictionary);
  if (dictionary_id < 0) {
    throw BadInput(where, "unknown ArUco dictionary '" + board.dictionary + "'",
                   "use one of OpenCV's predefined dictionaries, e.g. DICT_4X4_50");
  }
  const int markers_needed = (board.cols * board.rows) / 2;
  const int markers_available = cv::aruco::getPredefinedDictionary(dictionary_id)->bytesList.rows;
  if (markers_needed > markers_available) {
    throw BadInput(where,
                   "a " + fields[1] + " ChArUco board needs " + std::to_string(markers_needed) +
                       " markers but " + board.dictionary + " has only " +
                       std::to_string(markers_available),
                   "use a larger dictionary");
  }
  return board;
}

std::vector<Eigen::Vector3d> BoardCornersInBoard(const BoardSpec& spec) {
  // OpenCV's CharucoBoard numbers its inner corners row by row from the top-left inner corner,
  // one square in from the board's corner; checkerboard corners follow patternSize's order.
  const double offset = spec.type == BoardType::kCharuco ? spec.square_mm : 0.0;
  std::vector<Eigen::Vector3d> corners;
  corners.reserve(spec.CornerCount());
  for (int row = 0; row < spec.CornerRows(); ++row) {
    for (int col = 0; col < spec.CornerCols(); ++col) {
      corners.emplace_back(offset + col * spec.square_mm, offset + row * spec.square_mm, 0.0);
    }
  }
  return corners;
}

}  // namespace facecap
