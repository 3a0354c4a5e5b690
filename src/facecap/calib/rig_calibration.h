#pragma once

// Multi-camera calibration from board corners (paper section 2.2, issue 6): per camera, Zhang's
// method (cv::calibrateCamera) for intrinsics and distortion k1 k2 p1 p2 (and k3 where the
// corners give evidence for it); every camera's pose
// relative to camera 0 from the views they share, chained along a spanning tree of the
// view-sharing graph where a pair shares none; then one joint bundle adjustment
// (board_bundle_adjustment.h). Views that cannot help are rejected with a reason.

#include <optional>
#include <string>
#include <vector>

#include "facecap/calib/board.h"
#include "facecap/calib/board_bundle_adjustment.h"
#include "facecap/calib/board_detection.h"
#include "facecap/camera/rig.h"

namespace facecap {

// What one camera saw. Index t of every camera is the same moment (simultaneous captures).
struct CameraBoardViews {
  std::string name;
  int image_width = 0;
  int image_height = 0;
  std::vector<std::string> view_names;  // Image file or "cam0.mkv frame 7": names in messages.
  std::vector<std::optional<BoardObservation>> observations;  // nullopt: board not found.
};

struct RigCalibrationOptions {
  // A view needs this many corners, not all on one line (partly seen ChArUco boards).
  int min_corners = 8;
  // A view whose median corner error after its camera's own calibration exceeds this is an
  // outlier (a wrong detection); the median, not the RMS, so a few bad corners do not condemn a
  // view the robust adjustment can use.
  double max_view_error_px = 3.0;
  // A view whose median error from the initial rig exceeds this disagrees with the other
  // cameras (e.g. a board numbered from the other end).
  double max_rig_error_px = 15.0;
  // Cameras linked in the spanning tree must share at least this many views.
  int min_shared_views = 5;
  // k3 is estimated only where freeing it lowers the corners' squared error by this many noise
  // variances (a chi-square test with one degree of freedom: 10.83 is p = 0.001); elsewhere it
  // is held at 0, as OpenCV's CALIB_FIX_K3 does, because a narrow lens cannot tell it from k2.
  double min_k3_evidence = 10.83;
  BoardBundleAdjustmentOptions bundle_adjustment;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad option.
};

struct RejectedView {
  int view = 0;
  std::string name;
  std::string reason;
};

// One used view's corner errors after the joint adjustment, over the corners it kept: a view
// far above the others has a poorly detected board (blur, a steep tilt) worth a look.
struct ViewError {
  int view = 0;
  std::string name;
  int corners = 0;
  double rms_px = 0;
  double max_px = 0;
};

struct CameraCalibrationResult {
  std::string name;
  double rms_px = 0;                // After the joint adjustment, over its inlier corners.
  double single_camera_rms_px = 0;  // cv::calibrateCamera on this camera's views alone.
  double k3_evidence = 0;           // See RigCalibrationOptions::min_k3_evidence.
  bool k3_estimated = false;        // False: k3 held at 0.
  int views_used = 0;
  int corners_used = 0;
  int outlier_corners = 0;
  std::vector<RejectedView> views_rejected;
  std::vector<ViewError> view_errors;  // Per used view, in view order.
};

struct RigCalibration {
  Rig rig;  // Rig frame = camera 0's frame.
  // Per time step; nullopt where no camera's view was used.
  std::vector<std::optional<Rigid3>> rig_from_board;
  std::vector<CameraCalibrationResult> cameras;
  double rms_px = 0;  // Over every inlier corner of every camera.
  // (parent, child) camera pairs whose shared views gave child's initial pose.
  std::vector<std::pair<int, int>> spanning_tree;
  BoardBundleAdjustmentSummary bundle_adjustment;
};

// Throws facecap::Error (kBadInput) naming the camera (and its images) when: fewer than two
// cameras; cameras with different view counts; a camera where the board was never found or is
// usable in fewer than 3 views; a camera that shares no view with any other; cameras not linked
// to camera 0; linked cameras sharing fewer than min_shared_views views.
RigCalibration CalibrateRig(const BoardSpec& board, const std::vector<CameraBoardViews>& cameras,
                            const RigCalibrationOptions& options = {});

}  // namespace facecap
