#include "facecap/sim/board_renderer.h"

#include <Eigen/LU>
#include <algorithm>

#include "facecap/util/error.h"

namespace facecap {

void BoardLighting::Check() const {
  if (!(white_dn > 0 && white_dn <= 400))
    throw BadInput("board lighting", "white_dn must be in (0, 400]");
  if (!(ambient >= 0 && ambient <= 1))
    throw BadInput("board lighting", "ambient must be in [0, 1]");
  if (samples_per_axis < 1 || samples_per_axis > 16) {
    throw BadInput("board lighting", "samples_per_axis must be in [1, 16]");
  }
}

cv::Mat RenderBoardRadiance(const Camera& camera, const PixelRays& rays, const Board& board,
                            const Rigid3& rig_from_board, const BoardLighting& lighting) {
  lighting.Check();
  const Rigid3 cam_from_board = camera.cam_from_rig * rig_from_board;
  // A board point (X, Y, 0) maps to the camera as [r1 r2 t] (X, Y, 1): a homography between the
  // board plane and normalised image coordinates; its inverse takes a ray to the board point.
  Eigen::Matrix3d board_to_normalized;
  board_to_normalized.col(0) = cam_from_board.rotation.col(0);
  board_to_normalized.col(1) = cam_from_board.rotation.col(1);
  board_to_normalized.col(2) = cam_from_board.translation;
  const Eigen::Matrix3f normalized_to_board = board_to_normalized.inverse().cast<float>();

  // Lambert shading of the flat board under a distant light: one value for the whole board.
  const Eigen::Vector3d normal_in_rig = rig_from_board.rotation.col(2);
  const Eigen::Vector3d to_camera = camera.CenterInRig() - rig_from_board.translation;
  const Eigen::Vector3d facing_normal =
      normal_in_rig.dot(to_camera) > 0 ? normal_in_rig : -normal_in_rig;
  const double diffuse = std::max(0.0, facing_normal.dot(lighting.to_light_in_rig));
  const float lit_dn =
      static_cast<float>(lighting.white_dn * (lighting.ambient + (1 - lighting.ambient) * diffuse));

  const int n = lighting.samples_per_axis;
  std::vector<Eigen::Vector2f> offsets;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) offsets.emplace_back((i + 0.5f) / n - 0.5f, (j + 0.5f) / n - 0.5f);
  }
  const float weight = 1.0f / static_cast<float>(offsets.size());
  const float outer = 0.5f - 0.5f / n;
  const Eigen::Vector2f corners[4] = {
      {-outer, -outer}, {outer, -outer}, {-outer, outer}, {outer, outer}};

  cv::Mat radiance(camera.image_height, camera.image_width, CV_32FC1);
  for (int y = 0; y < camera.image_height; ++y) {
    float* row = radiance.ptr<float>(y);
    const float background = static_cast<float>(
        lighting.background_top_dn + (lighting.background_bottom_dn - lighting.background_top_dn) *
                                         y / std::max(1, camera.image_height - 1));
    for (int x = 0; x < camera.image_width; ++x) {
      const Eigen::Vector2f& centre = rays.Normalized(x, y);
      const Eigen::Matrix2f& jacobian = rays.Jacobian(x, y);
      auto sample = [&](const Eigen::Vector2f& offset) {
        const Eigen::Vector2f normalized = centre + jacobian * offset;
        const Eigen::Vector3f q =
            normalized_to_board * Eigen::Vector3f(normalized.x(), normalized.y(), 1);
        // q = (X, Y, 1) / depth: the board lies in front of the camera only for q_z > 0.
        const float albedo = q.z() > 0 ? board.Albedo(q.x() / q.z(), q.y() / q.z()) : -1.0f;
        return albedo < 0 ? background : albedo * lit_dn;
      };
      // Adaptive supersampling: when the four outermost samples agree the pixel lies inside one
      // uniform region (the board's smallest feature, a marker bit, spans several pixels), so
      // the full grid would give the same value; only pixels on an edge pay for all samples.
      const float first = sample(corners[0]);
      if (sample(corners[1]) == first && sample(corners[2]) == first &&
          sample(corners[3]) == first) {
        row[x] = first;
        continue;
      }
      float sum = 0;
      for (const Eigen::Vector2f& offset : offsets) sum += sample(offset);
      row[x] = sum * weight;
    }
  }
  return radiance;
}

}  // namespace facecap
