#include "facecap/sim/board.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "facecap/util/error.h"

namespace facecap {

namespace {

constexpr float kPaperAlbedo = 0.85f;
constexpr float kInkAlbedo = 0.05f;
// Texels per square: square edges fall exactly on texel boundaries, so the texture adds no
// error to the corner positions.
constexpr int kTexelsPerSquare = 100;

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, separator)) parts.push_back(part);
  return parts;
}

[[noreturn]] void BadSpec(const std::string& text, const std::string& what) {
  throw BadInput("--board '" + text + "'", what,
                 "use checkerboard:COLSxROWS:SQUARE_MM (e.g. checkerboard:9x6:25) or "
                 "charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICTIONARY (e.g. "
                 "charuco:7x5:30:22:DICT_4X4_50)");
}

double ParsePositive(const std::string& text, const std::string& part, const char* name) {
  char* end = nullptr;
  const double value = std::strtod(part.c_str(), &end);
  if (part.empty() || end != part.c_str() + part.size() || !(value > 0) || !std::isfinite(value)) {
    BadSpec(text, std::string(name) + " '" + part + "' must be a number > 0");
  }
  return value;
}

// cv::aruco dictionary by name ("DICT_4X4_50" or "4X4_50"); throws facecap::Error naming --board.
// Internal: calib/board.h has the public one, which sim does not link.
int ArucoDictionaryId(const std::string& name) {
  static const char* const kNames[] = {
      "4X4_50",  "4X4_100",  "4X4_250", "4X4_1000", "5X5_50",        "5X5_100",
      "5X5_250", "5X5_1000", "6X6_50",  "6X6_100",  "6X6_250",       "6X6_1000",
      "7X7_50",  "7X7_100",  "7X7_250", "7X7_1000", "ARUCO_ORIGINAL"};
  std::string key = name.rfind("DICT_", 0) == 0 ? name.substr(5) : name;
  for (char& c : key) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (int id = 0; id < static_cast<int>(std::size(kNames)); ++id) {
    if (key == kNames[id]) return id;  // The order of cv::aruco::PREDEFINED_DICTIONARY_NAME.
  }
  throw BadInput("--board", "unknown ArUco dictionary '" + name + "'",
                 "use one of DICT_4X4_50 ... DICT_7X7_1000 or DICT_ARUCO_ORIGINAL");
}

}  // namespace

BoardSpec BoardSpec::Parse(const std::string& text) {
  const std::vector<std::string> parts = Split(text, ':');
  BoardSpec spec;
  spec.text = text;
  if (parts.empty()) BadSpec(text, "is empty");
  if (parts[0] == "checkerboard") {
    spec.type = Type::kCheckerboard;
    if (parts.size() != 3) BadSpec(text, "a checkerboard has three parts");
  } else if (parts[0] == "charuco") {
    spec.type = Type::kCharuco;
    if (parts.size() != 5) BadSpec(text, "a ChArUco board has five parts");
  } else {
    BadSpec(text, "unknown board type '" + parts[0] + "'");
  }
  int columns = 0, rows = 0;
  char x = 0, tail = 0;
  if (std::sscanf(parts[1].c_str(), "%d%c%d%c", &columns, &x, &rows, &tail) != 3 ||
      (x != 'x' && x != 'X')) {
    BadSpec(text, "size '" + parts[1] + "' must read COLSxROWS, e.g. 9x6");
  }
  const int minimum = spec.type == Type::kCheckerboard ? 2 : 3;
  if (columns < minimum || rows < minimum || columns > 100 || rows > 100) {
    BadSpec(text, "size '" + parts[1] + "' must be between " + std::to_string(minimum) +
                      " and 100 each way");
  }
  spec.columns = columns;
  spec.rows = rows;
  spec.square_mm = ParsePositive(text, parts[2], "square size");
  if (spec.type == Type::kCharuco) {
    spec.marker_mm = ParsePositive(text, parts[3], "marker size");
    if (spec.marker_mm >= spec.square_mm) {
      BadSpec(text, "the marker must be smaller than the square");
    }
    ArucoDictionaryId(parts[4]);
    spec.dictionary = parts[4].rfind("DICT_", 0) == 0 ? parts[4] : "DICT_" + parts[4];
  }
  return spec;
}

Board::Board(const BoardSpec& spec) : spec_(spec) {
  const double s = spec.square_mm;
  texels_per_mm_ = kTexelsPerSquare / s;
  if (spec.type == BoardSpec::Type::kCheckerboard) {
    // Squares span [-s, columns * s] x [-s, rows * s]; one more square of white margin.
    for (int j = 0; j < spec.rows; ++j) {
      for (int i = 0; i < spec.columns; ++i) corners_in_board_.emplace_back(i * s, j * s, 0);
    }
    sheet_ = {-2 * s, -2 * s, (spec.columns + 1) * s, (spec.rows + 1) * s};
    const int squares_x = spec.columns + 1, squares_y = spec.rows + 1;
    texture_ = cv::Mat((squares_y + 2) * kTexelsPerSquare, (squares_x + 2) * kTexelsPerSquare,
                       CV_8UC1, cv::Scalar(kPaperAlbedo * 255));
    for (int y = 0; y < squares_y; ++y) {
      for (int x = 0; x < squares_x; ++x) {
        if ((x + y) % 2 != 0) continue;
        texture_(cv::Rect((x + 1) * kTexelsPerSquare, (y + 1) * kTexelsPerSquare, kTexelsPerSquare,
                          kTexelsPerSquare))
            .setTo(kInkAlbedo * 255);
      }
    }
    return;
  }

  const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(
      static_cast<cv::aruco::PREDEFINED_DICTIONARY_NAME>(ArucoDictionaryId(spec.dictionary)));
  const int marker_count = (spec.columns * spec.rows) / 2;
  if (marker_count > dictionary->bytesList.rows) {
    BadSpec(spec.text, "the board needs " + std::to_string(marker_count) + " markers, " +
                           spec.dictionary + " has " + std::to_string(dictionary->bytesList.rows));
  }
  charuco_ = cv::aruco::CharucoBoard::create(spec.columns, spec.rows, static_cast<float>(s),
                                             static_cast<float>(spec.marker_mm), dictionary);
  for (const cv::Point3f& corner : charuco_->chessboardCorners) {
    corners_in_board_.emplace_back(corner.x, corner.y, corner.z);
  }
  sheet_ = {-s, -s, (spec.columns + 1) * s, (spec.rows + 1) * s};
  const int width = (spec.columns + 2) * kTexelsPerSquare;
  const int height = (spec.rows + 2) * kTexelsPerSquare;
  texture_ = cv::Mat(height, width, CV_8UC1, cv::Scalar(kPaperAlbedo * 255));
  auto to_texel = [&](const cv::Point3f& p) {
    return cv::Point2f(static_cast<float>((p.x - sheet_[0]) * texels_per_mm_),
                       static_cast<float>((p.y - sheet_[1]) * texels_per_mm_));
  };
  // The squares holding a marker are white, the others black (ChArUco's layout), and each
  // marker is drawn where cv::aruco's objPoints put its corners, so the texture agrees with
  // OpenCV's board model whichever way its axes run.
  std::vector<bool> white(spec.columns * spec.rows, false);
  const int bits = dictionary->markerSize + 2;
  const int marker_texels = bits * 20;
  for (size_t m = 0; m < charuco_->ids.size(); ++m) {
    const std::vector<cv::Point3f>& corners = charuco_->objPoints[m];
    const cv::Point3f centre = 0.25f * (corners[0] + corners[1] + corners[2] + corners[3]);
    const int sx = static_cast<int>(std::floor(centre.x / s));
    const int sy = static_cast<int>(std::floor(centre.y / s));
    if (sx >= 0 && sx < spec.columns && sy >= 0 && sy < spec.rows)
      white[sy * spec.columns + sx] = true;
  }
  for (int y = 0; y < spec.rows; ++y) {
    for (int x = 0; x < spec.columns; ++x) {
      if (white[y * spec.columns + x]) continue;
      texture_(cv::Rect((x + 1) * kTexelsPerSquare, (y + 1) * kTexelsPerSquare, kTexelsPerSquare,
                        kTexelsPerSquare))
          .setTo(kInkAlbedo * 255);
    }
  }
  for (size_t m = 0; m < charuco_->ids.size(); ++m) {
    cv::Mat marker;
    cv::aruco::drawMarker(dictionary, charuco_->ids[m], marker_texels, marker, 1);
    // drawMarker gives 0 / 255; map to ink and paper albedo.
    marker.convertTo(marker, CV_8UC1, (kPaperAlbedo - kInkAlbedo), kInkAlbedo * 255);
    const std::vector<cv::Point3f>& corners = charuco_->objPoints[m];
    const cv::Point2f from[4] = {
        {0, 0},
        {static_cast<float>(marker_texels), 0},
        {static_cast<float>(marker_texels), static_cast<float>(marker_texels)},
        {0, static_cast<float>(marker_texels)}};
    const cv::Point2f to[4] = {to_texel(corners[0]), to_texel(corners[1]), to_texel(corners[2]),
                               to_texel(corners[3])};
    const cv::Mat warp = cv::getPerspectiveTransform(from, to);
    cv::Mat mask(marker.size(), CV_8UC1, cv::Scalar(255)), warped_mask;
    cv::warpPerspective(marker, marker, warp, texture_.size(), cv::INTER_NEAREST);
    cv::warpPerspective(mask, warped_mask, warp, texture_.size(), cv::INTER_NEAREST);
    marker.copyTo(texture_, warped_mask);
  }
  // Marker corners run left-top, right-top, right-bottom, left-bottom as seen from the front:
  // clockwise in an image whose y runs down. Seen from -z with y down that is a positive cross
  // product of (right-top - left-top) and (left-bottom - left-top).
  const std::vector<cv::Point3f>& first = charuco_->objPoints[0];
  const cv::Point3f a = first[1] - first[0], b = first[3] - first[0];
  front_is_negative_z_ = a.x * b.y - a.y * b.x > 0;
}

}  // namespace facecap
