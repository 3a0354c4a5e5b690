#include "facecap/calib/board_detection.h"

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

std::optional<BoardObservation> DetectCheckerboard(const cv::Mat& grey, const BoardSpec& spec) {
  const cv::Size pattern(spec.cols, spec.rows);
  std::vector<cv::Point2f> corners;
  bool found = cv::findChessboardCornersSB(
      grey, pattern, corners,
      cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
  if (!found) {
    // The classic detector copes with some images (strong blur, low contrast at the border)
    // where the sector-based one does not.
    found = cv::findChessboardCorners(grey, pattern, corners,
                                      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (!found) return std::nullopt;
    cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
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
