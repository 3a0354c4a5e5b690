#pragma once

// Triangulation of one point from every view that sees it (paper section 3.4, Eq. 1, in
// today's form, NOTES.md): linear DLT on undistorted normalised coordinates, then Gauss-Newton
// on the reprojection error in distorted pixels. Fixed-size Eigen types only: no allocation.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>

#include "facecap/camera/camera.h"

namespace facecap {

// One view of the point: the camera, the detected (distorted) pixel and its undistorted
// normalised coordinates (Camera::PixelToNormalized of the pixel, computed once by the caller).
struct TriangulationView {
  const Camera* camera = nullptr;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();
};

// Builds the view of `pixel` in `camera`, undistorting it.
TriangulationView MakeTriangulationView(const Camera& camera, const Eigen::Vector2d& pixel);

struct TriangulationOptions {
  // Gauss-Newton stops after this many steps or when a step is shorter than step_tolerance_mm.
  int max_iterations = 5;
  double step_tolerance_mm = 1e-6;
  // A point whose RMS reprojection error exceeds this is retried without its worst view (when
  // it has >= 3 views) and rejected if it still exceeds it. 0.75 px: some 5 times the
  // centroids' error on the standard take.
  double max_reprojection_px = 0.75;
  bool retry_without_worst_view = true;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

enum class TriangulationStatus {
  kOk,
  kDegenerate,           // Fewer than two views, or rays (nearly) parallel.
  kBehindCamera,         // The solution lies behind one of the cameras.
  kReprojectionTooLarge  // RMS error above max_reprojection_px, also after the retry.
};

// Views are indexed by their position in the input span; at most kMaxTriangulationViews.
inline constexpr int kMaxTriangulationViews = 64;

struct TriangulatedPoint {
  TriangulationStatus status = TriangulationStatus::kDegenerate;
  Eigen::Vector3d point_in_rig = Eigen::Vector3d::Zero();
  // RMS over the used views of the reprojection error (pixel distance), in px.
  double reprojection_rms_px = 0;
  // Bit k set: views[k] was used.
  std::uint64_t views_used = 0;
  // The view left out by the retry, or -1.
  int dropped_view = -1;

  bool ok() const { return status == TriangulationStatus::kOk; }
};

// Linear triangulation (DLT) on normalised coordinates: for each view with cam_from_rig = [R|t]
// and observation (x, y), the rows (x r3 - r1) X = t1 - x t3 and (y r3 - r2) X = t2 - y t3, solved
// in the least-squares sense for the inhomogeneous point X (its 4th coordinate fixed to 1: the
// face is at a finite distance, and a 3x3 normal-equation solve is much cheaper than an SVD).
// nullopt when fewer than two views or the rays are (nearly) parallel.
std::optional<Eigen::Vector3d> TriangulateLinear(std::span<const TriangulationView> views,
                                                 std::uint64_t views_used = ~std::uint64_t{0});

// Gauss-Newton on sum_k |Project_k(X) - pixel_k|^2 over the views in `views_used`, with the
// analytic Jacobian of the distorted projection, from `initial_in_rig`. Writes the RMS error.
// nullopt when the point falls behind a camera.
std::optional<Eigen::Vector3d> RefineByGaussNewton(std::span<const TriangulationView> views,
                                                   std::uint64_t views_used,
                                                   const Eigen::Vector3d& initial_in_rig,
                                                   const TriangulationOptions& options,
                                                   double* reprojection_rms_px);

// DLT, then Gauss-Newton, then the retry without the worst view (see TriangulationOptions).
TriangulatedPoint Triangulate(std::span<const TriangulationView> views,
                              const TriangulationOptions& options = {});

// RMS over the views in `views_used` of the pixel distance between Project(point) and the
// detection; infinite when the point is behind one of them.
double ReprojectionRmsPx(std::span<const TriangulationView> views, std::uint64_t views_used,
                         const Eigen::Vector3d& point_in_rig);

}  // namespace facecap
