#include "facecap/calib/capture_calibration.h"

#include <memory>

#include "facecap/calib/capture_reader.h"
#include "facecap/util/error.h"
#include "facecap/util/progress.h"

namespace facecap {

RigCalibration CalibrateCaptureFolder(const std::filesystem::path& dir, const BoardSpec& board,
                                      const RigCalibrationOptions& options, bool progress) {
  options.Check();
  const std::vector<CaptureCamera> captures = ListCaptureCameras(dir);
  // Image folders are counted before any image is read, so a wrong count fails at once.
  for (const CaptureCamera& capture : captures) {
    if (!capture.is_video && !captures[0].is_video &&
        capture.images.size() != captures[0].images.size()) {
      throw BadInput("camera '" + capture.name + "' (" + capture.source.string() + ")",
                     "has " + std::to_string(capture.images.size()) + " images but camera '" +
                         captures[0].name + "' has " + std::to_string(captures[0].images.size()),
                     "every camera needs one image per capture, in the same order");
    }
  }
  int64_t total = 0;
  for (const CaptureCamera& capture : captures) total += capture.images.size();
  std::unique_ptr<ProgressBar> bar;
  if (progress && total > 0) bar = std::make_unique<ProgressBar>("detect board", total, "images");

  std::vector<CameraBoardViews> cameras;
  int64_t done = 0;
  for (const CaptureCamera& capture : captures) {
    CameraBoardViews views;
    views.name = capture.name;
    std::string first_name;
    ForEachCaptureFrame(capture, [&](int, const std::string& name, const cv::Mat& image) {
      if (views.view_names.empty()) {
        views.image_width = image.cols;
        views.image_height = image.rows;
        first_name = name;
      } else if (image.cols != views.image_width || image.rows != views.image_height) {
        throw BadInput(name,
                       "is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                           " but " + first_name + " of the same camera '" + capture.name + "' is " +
                           std::to_string(views.image_width) + "x" +
                           std::to_string(views.image_height),
                       "all images of one camera must have the same size");
      }
      views.view_names.push_back(name);
      views.observations.push_back(DetectBoard(image, board));
      if (bar) bar->Update(++done);
    });
    cameras.push_back(std::move(views));
  }
  if (bar) bar->Finish();
  return CalibrateRig(board, cameras, options);
}

}  // namespace facecap
