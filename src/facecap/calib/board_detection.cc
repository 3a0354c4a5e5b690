#include "facecap/calib/board_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace facecap {
namespace {

cv::Mat ToGrey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

// Mean grey level of the square whose top-left corner is `corner` (row-major id).
double SquareBrightness(const cv::Mat& grey, const std::vector<cv::Point2f>& corners, int cols,
                        int corner) {
  const cv::Point2f centre = 0.25f * (corners[corner] + corners[corner + 1] +
                                      corners[corner + cols] + corners[corner + cols + 1]);
  const cv::Rect window(cv::Point(static_cast<int>(centre.x) - 1, static_cast<int>(centre.y) - 1),
                        cv::Size(3, 3));
  return cv::mean(grey(window & cv::Rect(0, 0, grey.cols, grey.rows)))[0];
}

std::optional<BoardObservation> DetectCheckerboard(const cv::Mat& grey, const BoardSpec& spec) {
  const cv::Size pattern(spec.cols, spec.rows);
  std::vector<cv::Point2f> corners;
  // The classic detector with sub-pixel refinement: the sector-based findChessboardCornersSB
  // took over a second per image here, too slow for hundreds of calibration images.
  if (!cv::findChessboardCorners(grey, pattern, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return std::nullopt;
  }
  cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  // OpenCV may number the corners from either end. With one odd and one even count of inner
  // corners (ParseBoardSpec), a half turn swaps the colour of the square at corner 0, so every
  // camera numbers alike when that square is the dark one: square (0,0) outside the corner grid
  // shares its colour with its diagonal neighbour, the first square inside it.
  if (SquareBrightness(grey, corners, spec.cols, 0) >
      SquareBrightness(grey, corners, spec.cols, 1)) {
    std::reverse(corners.begin(), corners.end());
  }
  BoardObservation observation;
  for (int id = 0; id < static_cast<int>(corners.size()); ++id) {
    observation.corner_ids.push_back(id);
    observation.corners_px.emplace_back(corners[id].x, corners[id].y);
  }
  return observation;
}

std::optional<BoardObservation> DetectCharuco(const cv::Mat& grey, const BoardSpec& spec) {
  const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(
      static_cast<cv::aruco::PREDEFINED_DICTIONARY_NAME>(ArucoDictionaryId(spec.dictionary)));
  const cv::Ptr<cv::aruco::CharucoBoard> board =
      cv::aruco::CharucoBoard::create(spec.cols, spec.rows, static_cast<float>(spec.square_mm),
                                      static_cast<float>(spec.marker_mm), dictionary);
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(grey, dictionary, marker_corners, marker_ids, parameters);
  if (marker_ids.empty()) return std::nullopt;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, board, corners, ids);
  if (ids.empty()) return std::nullopt;
  // interpolateCornersCharuco refines each corner in a window large enough to take in the
  // edges of the markers beside it, which pulls the corner off the squares' crossing (by about
  // half a pixel on the simulated preset). Refined again in a window that stays clear of those
  // markers, the corners become as accurate as a checkerboard's. A marker's nearest corner lies
  // on the diagonal of its square, (square - marker) / 2 along both sides from the board corner:
  // in the image, that share of the square's diagonal. cornerSubPix's window is a square about
  // the corner, so what must stay outside it is the diagonal's larger image coordinate; a steep,
  // turned view shears the squares so that one diagonal is far shorter than the sides (measured
  // on the sides alone, the window took in the markers there and put corners 1-3 px off).
  std::map<int, cv::Point2f> corner_by_id;
  for (size_t i = 0; i < ids.size(); ++i) corner_by_id[ids[i]] = corners[i];
  const double gap_share = 0.5 * (spec.square_mm - spec.marker_mm) / spec.square_mm;
  const auto chebyshev = [](const cv::Point2f& offset) {
    return std::max(std::abs(offset.x), std::abs(offset.y));
  };
  double clear_px = std::numeric_limits<double>::infinity();
  for (const auto& [id, corner] : corner_by_id) {
    if ((id + 1) % spec.CornerCols() == 0) continue;  // Last column: no right neighbour.
    const auto right = corner_by_id.find(id + 1);
    const auto below = corner_by_id.find(id + spec.CornerCols());
    if (right == corner_by_id.end() || below == corner_by_id.end()) continue;
    const cv::Point2f along_row = right->second - corner, along_column = below->second - corner;
    clear_px = std::min({clear_px, gap_share * chebyshev(along_row + along_column),
                         gap_share * chebyshev(along_row - along_column),
                         0.5 * chebyshev(along_row), 0.5 * chebyshev(along_column)});
  }
  if (std::isfinite(clear_px)) {
    const int half_window = std::max(2, static_cast<int>(0.8 * clear_px));
    cv::cornerSubPix(grey, corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  }
  BoardObservation observation;
  for (size_t i = 0; i < ids.size(); ++i) {
    observation.corner_ids.push_back(ids[i]);
    observation.corners_px.emplace_back(corners[i].x, corners[i].y);
  }
  return observation;
}

}  // namespace

std::optional<BoardObservation> DetectBoard(const cv::Mat& image, const BoardSpec& spec) {
  const cv::Mat grey = ToGrey(image);
  return spec.type == BoardType::kCheckerboard ? DetectCheckerboard(grey, spec)
                                               : DetectCharuco(grey, spec);
}

}  // namespace facecap
