#include "facecap/track/initial_labelling.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "facecap/geometry/horn_alignment.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// The four proper sign choices of the statistic method differ by half turns about the
// template's principal axes: q = R (c + H (p - c)) + t' with H = U diag(s) U^T, s having two -1.
std::vector<Rigid3> SignAlternatives(std::span<const Eigen::Vector3d> positions_in_face,
                                     const Rigid3& rig_from_face) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : positions_in_face) centroid += p;
  centroid /= static_cast<double>(positions_in_face.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : positions_in_face) {
    scatter += (p - centroid) * (p - centroid).transpose();
  }
  const Eigen::Matrix3d axes =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors();
  std::vector<Rigid3> alternatives = {rig_from_face};
  for (const Eigen::Vector3d& signs :
       {Eigen::Vector3d(1, -1, -1), Eigen::Vector3d(-1, 1, -1), Eigen::Vector3d(-1, -1, 1)}) {
    const Eigen::Matrix3d half_turn = axes * signs.asDiagonal() * axes.transpose();
    const Rigid3 face_flip(half_turn, centroid - half_turn * centroid);
    alternatives.push_back(rig_from_face * face_flip);
  }
  return alternatives;
}

}  // namespace

void InitialLabellingOptions::Check() const {
  statistic.Check();
  triangle.Check();
  icp.Check();
  const std::string where = "initial labelling options";
  if (!(min_labelled_fraction > 0 && min_labelled_fraction <= 1)) {
    throw BadInput(where + ": min_labelled_fraction", "must be in (0, 1]");
  }
  if (min_rigid_labelled < 3) throw BadInput(where + ": min_rigid_labelled", "must be >= 3");
  if (!(max_rms_residual_mm > 0)) throw BadInput(where + ": max_rms_residual_mm", "must be > 0");
}

InitialLabelling LabelInitialFrame(const MarkerTemplate& layout,
                                   std::span<const Eigen::Vector3d> points_in_rig,
                                   const InitialLabellingOptions& options) {
  options.Check();
  InitialLabelling result;
  const int markers = layout.size();
  const int needed = static_cast<int>(std::ceil(options.min_labelled_fraction * markers));
  result.point_of_marker.assign(markers, -1);
  if (static_cast<int>(points_in_rig.size()) < needed) {
    result.status = LabellingStatus::kTooFewPoints;
    result.message = std::to_string(points_in_rig.size()) + " points for " +
                     std::to_string(markers) + " markers (at least " + std::to_string(needed) +
                     " needed)";
    return result;
  }
  const std::vector<Eigen::Vector3d> neutral = layout.NeutralPositions();
  std::vector<Rigid3> starts;
  std::vector<std::string> failures;
  const StatisticAlignment statistic = AlignStatistic(neutral, points_in_rig, options.statistic);
  if (statistic.ok()) {
    starts = SignAlternatives(neutral, statistic.q_from_p);
  } else {
    failures.push_back("statistic method: " + statistic.message);
  }
  CongruentTriangleOptions triangle_options = options.triangle;
  triangle_options.min_support = std::max(3, needed / 2);
  const CongruentTriangleMatch triangle =
      FindLargestCongruentTriangle(neutral, points_in_rig, triangle_options);
  if (triangle.found()) {
    starts.push_back(triangle.current_from_reference);
  } else {
    failures.push_back("congruent triangle: " + triangle.message);
  }
  AssignmentIcpResult best;
  for (const Rigid3& start : starts) {
    AssignmentIcpResult icp = RegisterByAssignment(neutral, points_in_rig, start, options.icp);
    if (!icp.ok) {
      const std::string failure = "ICP: " + icp.message;
      if (std::find(failures.begin(), failures.end(), failure) == failures.end()) {
        failures.push_back(failure);
      }
      continue;
    }
    if (!best.ok || icp.assigned > best.assigned ||
        (icp.assigned == best.assigned && icp.rms_residual_mm < best.rms_residual_mm)) {
      best = std::move(icp);
    }
  }
  if (!best.ok) {
    result.status = LabellingStatus::kNoRegistration;
    result.message = "no registration of the template: ";
    for (size_t i = 0; i < failures.size(); ++i) result.message += (i ? "; " : "") + failures[i];
    return result;
  }
  result.point_of_marker = best.point_of_marker;
  result.labelled = best.assigned;
  result.rms_residual_mm = best.rms_residual_mm;
  std::vector<Eigen::Vector3d> rigid_face, rigid_rig;
  for (const int m : layout.RigidIndices()) {
    if (best.point_of_marker[m] < 0) continue;
    rigid_face.push_back(neutral[m]);
    rigid_rig.push_back(points_in_rig[best.point_of_marker[m]]);
  }
  result.rigid_labelled = static_cast<int>(rigid_face.size());
  const HornAlignment horn = AlignHorn(rigid_face, rigid_rig);
  if (horn.ok()) {
    result.rig_from_face = horn.q_from_p;
    result.rigid_rms_residual_mm = horn.rms_residual;
  }
  std::ostringstream account;
  account << result.labelled << " of " << markers << " markers labelled (" << result.rigid_labelled
          << " rigid), residual " << result.rms_residual_mm << " mm";
  if (result.labelled < needed || result.rigid_labelled < options.min_rigid_labelled ||
      !horn.ok()) {
    result.status = LabellingStatus::kTooFewLabelled;
    result.message = account.str() + "; at least " + std::to_string(needed) + " markers and " +
                     std::to_string(options.min_rigid_labelled) + " rigid ones are needed" +
                     (horn.ok() ? "" : " (head pose: " + horn.message + ")");
    return result;
  }
  if (result.rms_residual_mm > options.max_rms_residual_mm) {
    result.status = LabellingStatus::kResidualTooLarge;
    result.message = account.str() + " exceeds " + std::to_string(options.max_rms_residual_mm) +
                     " mm: the frame does not fit the neutral template";
    return result;
  }
  result.status = LabellingStatus::kLabelled;
  result.message = account.str();
  return result;
}

}  // namespace facecap
