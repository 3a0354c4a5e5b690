#pragma once

// The face presets of facecap simulate (issue 4): a performer with markers, driven by the
// performance script, rendered by every camera of the rig and written as a take folder with
// ground truth (DESIGN.md, Contracts):
//
//   rig.yaml, layout.yaml, cam0.mkv ... (or cam0/000000.png ...), and truth/:
//   markers.csv     frame,time_s,marker,x_mm,y_mm,z_mm          (rig frame, every marker)
//   visibility.csv  frame,camera,marker,visible,visible_fraction,u_px,v_px,view_angle_deg
//                   (fraction = share of the disc's area seen; visible = at least half, seen
//                    at most 70 deg from face on (marker_visibility.h); u, v = projected centre
//                    with distortion; angle between the disc's normal and the line of sight)
//   head_pose.csv   frame,time_s,rx,ry,rz,tx_mm,ty_mm,tz_mm      (rig_from_face)
//   muscles.csv     frame,time_s,<muscle names...>,mouth_open,eyelid_left,eyelid_right
//   eyes.csv        frame,time_s,left_status,right_status,left_ratio,right_ratio
//   events.csv      frame,event,detail (stress: "teeth" for each run of frames camera 0 sees them)
//   rig.yaml        the rig rendered
//
// Image formation per frame and camera: `passes` passes (more in fast motion) spread over the
// exposure with sub-pixel jitter (anti-aliasing and motion blur); the middle one, at the frame
// time and unjittered, also gives the truth visibility from its depth buffer; then the sensor
// (vignetting, defocus, shot and read noise, 8 bits).

#include <cstdint>
#include <filesystem>
#include <functional>

#include "facecap/camera/rig.h"
#include "facecap/io/take_folder.h"
#include "facecap/sim/performance.h"
#include "facecap/sim/performer.h"
#include "facecap/sim/rasterizer.h"
#include "facecap/sim/sensor.h"

namespace facecap {

struct FaceTakeOptions {
  bool stress = false;
  double fps = 30;
  int frames = 300;
  uint64_t seed = 1;
  FrameFormat format = FrameFormat::kVideo;
  Eigen::Vector3d target_in_rig = Eigen::Vector3d(200, 0, 800);
  // Passes per image (sub-pixel jitter and sub-frame time; odd) and the exposure they spread
  // over. Three passes with the defocus blur hide the staircase of edges; a frame whose head
  // motion moves a marker's image more than a pixel between passes gets more (face_take.cc,
  // kMaxBlurStepPx), so that motion blur is a smear. exposure_s = 0: no motion blur.
  int passes = 3;
  double exposure_s = 0.008;
  SensorOptions sensor;
  RenderLighting lighting;
  bool show_progress = true;

  // The stress preset's settings: fast turns, occluder, dark camera, teeth, specular skin,
  // eyebrows and hair, more noise and motion blur.
  static FaceTakeOptions Stress();
  void Check() const;
};

// Writes layout.yaml for the performer's markers (the face layer's WriteLayout for a face model).
using LayoutWriter = std::function<void(const std::filesystem::path&)>;

void WriteFaceTake(const Rig& rig, const Performer& performer, const FaceTakeOptions& options,
                   const LayoutWriter& write_layout, const std::filesystem::path& out);

// One frame-set rendered (for the benchmark): images of every camera at frame `frame`.
class FaceTakeRenderer {
 public:
  FaceTakeRenderer(const Rig& rig, const Performer& performer, const FaceTakeOptions& options);
  ~FaceTakeRenderer();

  struct FrameTruth {
    double time_s = 0;
    Rigid3 rig_from_face;
    Eigen::VectorXd contractions;
    std::vector<Eigen::Vector3d> markers_in_rig;
    std::vector<Eigen::Vector3d> marker_normals_in_rig;
    // visibility[camera][marker]
    std::vector<std::vector<double>> visible_fraction;
    std::vector<std::vector<Eigen::Vector2d>> centre_px;
    // Per camera and marker: the angle between the disc's normal and the line of sight, degrees.
    std::vector<std::vector<double>> view_angle_deg;
    std::vector<cv::Mat> images;  // CV_8UC1 per camera.
  };
  // Frames must be rendered in increasing order (deformations are cached between frames).
  FrameTruth Render(int frame);

  const Performance& performance() const;
  // Events of the stress preset's props (occluder, dark camera, and the teeth seen by camera 0 in
  // the frames rendered so far) on top of the performance's.
  std::vector<PerformanceEvent> Events() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace facecap
