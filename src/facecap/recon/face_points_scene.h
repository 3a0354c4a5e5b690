#pragma once

// A synthetic frame for the reconstruction's tests and benchmark: markers spread over a
// face-sized half-ellipsoid in front of a rig, projected into every camera that sees them, with
// optional pixel noise. The truth says which marker each detection images.

#include <Eigen/Core>
#include <vector>

#include "facecap/camera/rig.h"

namespace facecap {

struct FacePointsSceneOptions {
  int marker_count = 60;
  // Semi-axes of the half-ellipsoid (width, height, depth), in mm: a face 150 x 230 x 100 mm.
  Eigen::Vector3d semi_axes_mm = Eigen::Vector3d(75, 115, 100);
  // Markers closer than this are resampled (real markers do not overlap).
  double min_spacing_mm = 12;
  // Fraction of the markers seen by three or more cameras that one camera misses.
  double occluded_fraction = 0.2;
  // Standard deviation of the Gaussian noise on every pixel coordinate.
  double noise_px = 0;
  unsigned seed = 1;
};

struct FacePointsScene {
  std::vector<Eigen::Vector3d> markers_in_rig;
  // Per camera, its detections (shuffled) and the marker each one images.
  std::vector<std::vector<Eigen::Vector2d>> pixels;
  std::vector<std::vector<int>> marker_of_detection;
  // Per marker, the number of cameras that see it (>= 2 for every marker).
  std::vector<int> view_count;
};

// The half-ellipsoid is centred on StandardRigTargetInRig and faces the mean camera centre;
// a marker is seen by a camera when it projects into the image and its surface faces the camera.
FacePointsScene MakeFacePointsScene(const Rig& rig, const FacePointsSceneOptions& options = {});

}  // namespace facecap
