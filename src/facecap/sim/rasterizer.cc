#include "facecap/sim/rasterizer.h"

#include <algorithm>
#include <cmath>

namespace facecap {

namespace {
constexpr float kNearMm = 10;
constexpr int kMaxSubdivision = 6;
}  // namespace

void AssignDiscsToTriangles(const std::vector<RenderDisc>& discs, float margin_mm,
                            RenderMesh& mesh) {
  std::vector<std::vector<int>> per_triangle(mesh.triangles.size());
  bool any = false;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& triangle = mesh.triangles[t];
    for (size_t d = 0; d < discs.size(); ++d) {
      const float reach = discs[d].radius_mm + margin_mm;
      // The triangle may touch the disc when its nearest point is within reach; its vertices'
      // distances bound that from above by at most the longest edge, added to the reach.
      const Eigen::Vector3f& a = mesh.positions_in_rig[triangle[0]];
      const Eigen::Vector3f& b = mesh.positions_in_rig[triangle[1]];
      const Eigen::Vector3f& c = mesh.positions_in_rig[triangle[2]];
      const float edge = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
      const float nearest =
          std::min({(a - discs[d].centre_in_rig).norm(), (b - discs[d].centre_in_rig).norm(),
                    (c - discs[d].centre_in_rig).norm()});
      if (nearest <= reach + edge) {
        per_triangle[t].push_back(static_cast<int>(d));
        any = true;
      }
    }
  }
  mesh.disc_begin.clear();
  mesh.disc_index.clear();
  if (!any) return;
  mesh.disc_begin.reserve(mesh.triangles.size() + 1);
  for (const std::vector<int>& list : per_triangle) {
    mesh.disc_begin.push_back(static_cast<int>(mesh.disc_index.size()));
    mesh.disc_index.insert(mesh.disc_index.end(), list.begin(), list.end());
  }
  mesh.disc_begin.push_back(static_cast<int>(mesh.disc_index.size()));
}

Rasterizer::Rasterizer(const Camera& camera)
    : camera_(camera), width_(camera.image_width), height_(camera.image_height) {
  fx_ = static_cast<float>(camera.fx);
  fy_ = static_cast<float>(camera.fy);
  cx_ = static_cast<float>(camera.cx);
  cy_ = static_cast<float>(camera.cy);
  k1_ = static_cast<float>(camera.distortion.k1);
  k2_ = static_cast<float>(camera.distortion.k2);
  p1_ = static_cast<float>(camera.distortion.p1);
  p2_ = static_cast<float>(camera.distortion.p2);
  k3_ = static_cast<float>(camera.distortion.k3);
  cam_from_rig_rotation_ = camera.cam_from_rig.rotation.cast<float>();
  cam_from_rig_translation_ = camera.cam_from_rig.translation.cast<float>();
  const size_t pixels = static_cast<size_t>(width_) * height_;
  depth_.assign(pixels, 0.0f);
  pass_.assign(pixels, 0.0f);
  disc_shares_.assign(pixels, PixelDiscShares{});
  background_.assign(height_, 0.0f);
  accumulated_ = cv::Mat(height_, width_, CV_32FC1, cv::Scalar(0));
  min_x_ = 0;
  min_y_ = 0;
  max_x_ = width_ - 1;
  max_y_ = height_ - 1;
}

void Rasterizer::BeginFrame() { accumulated_.setTo(0); }

Rasterizer::Vertex Rasterizer::Project(const Eigen::Vector3f& point_in_cam) const {
  Vertex vertex;
  vertex.point_in_cam = point_in_cam;
  if (point_in_cam.z() < kNearMm) return vertex;
  // Camera::ProjectFromCam in single precision (the same OpenCV model, camera.h).
  const float inverse_depth = 1.0f / point_in_cam.z();
  const float x = point_in_cam.x() * inverse_depth, y = point_in_cam.y() * inverse_depth;
  const float r2 = x * x + y * y;
  const float radial = 1 + r2 * (k1_ + r2 * (k2_ + r2 * k3_));
  const float xd = x * radial + 2 * p1_ * x * y + p2_ * (r2 + 2 * x * x);
  const float yd = y * radial + p1_ * (r2 + 2 * y * y) + 2 * p2_ * x * y;
  vertex.x = fx_ * xd + cx_ + jitter_.x();
  vertex.y = fy_ * yd + cy_ + jitter_.y();
  vertex.inverse_depth = inverse_depth;
  vertex.in_front = true;
  return vertex;
}

void Rasterizer::ProjectMesh(const RenderMesh& mesh, const RenderLighting* lighting) {
  vertices_.resize(mesh.positions_in_rig.size());
  Eigen::Vector3f to_light = Eigen::Vector3f::Zero();
  if (lighting) to_light = cam_from_rig_rotation_ * lighting->to_light_in_rig;
  for (size_t i = 0; i < mesh.positions_in_rig.size(); ++i) {
    const Eigen::Vector3f point_in_cam =
        cam_from_rig_rotation_ * mesh.positions_in_rig[i] + cam_from_rig_translation_;
    Vertex& vertex = vertices_[i];
    vertex = Project(point_in_cam);
    const Eigen::Vector3f normal = cam_from_rig_rotation_ * mesh.normals_in_rig[i];
    vertex.normal_in_cam = normal;
    if (!lighting || !vertex.in_front) continue;
    const float diffuse = std::max(0.0f, normal.dot(to_light));
    const float light =
        lighting->white_dn * (lighting->ambient + (1 - lighting->ambient) * diffuse);
    float specular = 0;
    if (!mesh.gloss.empty() && mesh.gloss[i] > 0 && diffuse > 0) {
      // Blinn-Phong: the half vector between the light and the view direction.
      const Eigen::Vector3f half = (to_light - point_in_cam.normalized()).normalized();
      specular = lighting->white_dn * mesh.gloss[i] *
                 std::pow(std::max(0.0f, normal.dot(half)), lighting->specular_exponent);
    }
    vertex.light = light;
    vertex.specular = specular;
    vertex.radiance = light * mesh.albedo[i] + specular;
  }
}

void Rasterizer::PixelDiscShares::Cover(int disc, float coverage) {
  share[0] *= 1 - coverage;
  share[1] *= 1 - coverage;
  const int slot = share[0] <= share[1] ? 0 : 1;
  if (coverage > share[slot]) {
    this->disc[slot] = disc;
    share[slot] = coverage;
  }
}

float Rasterizer::DiscShare(const Eigen::Vector3f& point_in_cam, int d, float& t) const {
  const Eigen::Vector3f& normal = disc_normals_in_cam_[d];
  const float facing = point_in_cam.dot(normal);
  if (facing >= 0) return 0;  // Seen from behind, or edge on.
  t = discs_in_cam_[d].dot(normal) / facing;
  if (t <= 0) return 0;
  const Eigen::Vector3f from_centre = t * point_in_cam - discs_in_cam_[d];
  const float distance2 = from_centre.squaredNorm();
  // A sensor pixel integrates the light over its area. The disc's share of the pixel is taken as
  // a ramp one pixel wide across its rim in the image (the box filter's response to a straight
  // edge): the rim's distance in pixels is its distance on the plane over the rate at which that
  // distance changes per pixel. Point samples, even jittered over a few passes, alias the rim and
  // move a small disc's image by up to a tenth of a pixel against its projected centre.
  const float mm_per_px = RimMillimetresPerPixel(point_in_cam, normal, from_centre, t);
  const float reach = disc_radius_[d] + 0.5f * mm_per_px;
  if (distance2 >= reach * reach) return 0;
  return std::clamp((disc_radius_[d] - std::sqrt(distance2)) / mm_per_px + 0.5f, 0.0f, 1.0f);
}

float Rasterizer::DrawnDiscShareAt(int x, int y, int disc) const {
  const PixelDiscShares& shares = disc_shares_[static_cast<size_t>(y) * width_ + x];
  for (int slot = 0; slot < 2; ++slot)
    if (shares.disc[slot] == disc) return shares.share[slot];
  return 0;
}

float Rasterizer::UnoccludedDiscShareAt(int x, int y, int disc) const {
  // The pixel's sample in the last pass looked at the scene point that projects to its centre
  // less the pass's jitter.
  const Eigen::Vector3f ray =
      camera_.PixelToRayInCam(Eigen::Vector2d(x - jitter_.x(), y - jitter_.y())).cast<float>();
  float t = 0;
  return DiscShare(ray, disc, t);
}

float Rasterizer::RimMillimetresPerPixel(const Eigen::Vector3f& point_in_cam,
                                         const Eigen::Vector3f& normal_in_cam,
                                         const Eigen::Vector3f& from_centre, float t) const {
  // The line of sight t x point meets the plane (normal . (q - centre) = 0); a step of one pixel
  // moves the point's ray by z / f along x or y, and its meeting with the plane by
  // dq = t (dr - r (n . dr) / (n . r)), whatever the length of r. The distance from the centre
  // changes by the radial component of dq. Pinhole: the lens's distortion changes that rate by a
  // few percent only.
  const float facing = point_in_cam.dot(normal_in_cam);
  const float step_x = point_in_cam.z() / fx_, step_y = point_in_cam.z() / fy_;
  const Eigen::Vector3f dq_dx =
      t * (Eigen::Vector3f(step_x, 0, 0) - point_in_cam * (normal_in_cam.x() * step_x / facing));
  const Eigen::Vector3f dq_dy =
      t * (Eigen::Vector3f(0, step_y, 0) - point_in_cam * (normal_in_cam.y() * step_y / facing));
  const float distance = from_centre.norm();
  if (distance < 1e-6f) return std::max(dq_dx.norm(), dq_dy.norm());
  const Eigen::Vector3f radial = from_centre / distance;
  return std::max(std::hypot(radial.dot(dq_dx), radial.dot(dq_dy)), 1e-6f);
}

void Rasterizer::RasterTriangle(const Vertex& a, const Vertex& b, const Vertex& c, const int* discs,
                                int disc_count, int depth) {
  if (!a.in_front || !b.in_front || !c.in_front) return;
  const float min_xf = std::min({a.x, b.x, c.x}), max_xf = std::max({a.x, b.x, c.x});
  const float min_yf = std::min({a.y, b.y, c.y}), max_yf = std::max({a.y, b.y, c.y});
  if (max_xf < 0 || max_yf < 0 || min_xf > width_ - 1 || min_yf > height_ - 1) return;
  if ((max_xf - min_xf > kMaxEdgePx || max_yf - min_yf > kMaxEdgePx) && depth < kMaxSubdivision) {
    // Lens distortion bends a large triangle's edges: split at the 3-D midpoints and project
    // those, so the drawn outline follows the lens.
    auto midpoint = [&](const Vertex& p, const Vertex& q) {
      Vertex m = Project(0.5f * (p.point_in_cam + q.point_in_cam));
      m.radiance = 0.5f * (p.radiance + q.radiance);
      m.light = 0.5f * (p.light + q.light);
      m.specular = 0.5f * (p.specular + q.specular);
      return m;
    };
    const Vertex ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    RasterTriangle(a, ab, ca, discs, disc_count, depth + 1);
    RasterTriangle(ab, b, bc, discs, disc_count, depth + 1);
    RasterTriangle(ca, bc, c, discs, disc_count, depth + 1);
    RasterTriangle(ab, bc, ca, discs, disc_count, depth + 1);
    return;
  }
  const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (std::abs(area) < 1e-12f) return;
  const float inverse_area = 1.0f / area;
  const int x0 = std::max(0, static_cast<int>(std::ceil(min_xf)));
  const int x1 = std::min(width_ - 1, static_cast<int>(std::floor(max_xf)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(min_yf)));
  const int y1 = std::min(height_ - 1, static_cast<int>(std::floor(max_yf)));
  if (x0 > x1 || y0 > y1) return;
  min_x_ = std::min(min_x_, x0);
  max_x_ = std::max(max_x_, x1);
  min_y_ = std::min(min_y_, y0);
  max_y_ = std::max(max_y_, y1);

  // Barycentric weights of a and b as edge functions, stepped incrementally along x.
  const float dwa_dx = (b.y - c.y) * inverse_area, dwa_dy = (c.x - b.x) * inverse_area;
  const float dwb_dx = (c.y - a.y) * inverse_area, dwb_dy = (a.x - c.x) * inverse_area;
  const float wa_origin = ((b.x - x0) * (c.y - y0) - (b.y - y0) * (c.x - x0)) * inverse_area;
  const float wb_origin = ((c.x - x0) * (a.y - y0) - (c.y - y0) * (a.x - x0)) * inverse_area;
  // Attributes divided by depth interpolate linearly on screen (perspective-correct).
  const float ia = a.inverse_depth, ib = b.inverse_depth, ic = c.inverse_depth;
  const float ra = a.radiance * ia, rb = b.radiance * ib, rc = c.radiance * ic;
  constexpr float kInside = -1e-6f;
  const float dwc_dx = -dwa_dx - dwb_dx;
  const float inverse_dwa_dx = dwa_dx != 0 ? 1.0f / dwa_dx : 0.0f;
  const float inverse_dwb_dx = dwb_dx != 0 ? 1.0f / dwb_dx : 0.0f;
  const float inverse_dwc_dx = dwc_dx != 0 ? 1.0f / dwc_dx : 0.0f;

  for (int y = y0; y <= y1; ++y) {
    const float wa_row = wa_origin + (y - y0) * dwa_dy;
    const float wb_row = wb_origin + (y - y0) * dwb_dy;
    const float wc_row = 1.0f - wa_row - wb_row;
    // The span of this row inside all three edges, solved from the edge functions instead of
    // testing every pixel of the bounding box (half of which lies outside a triangle). The span
    // is widened by 1e-4 px so that a pixel centre on a shared edge is never missed by both.
    float low = static_cast<float>(x0), high = static_cast<float>(x1);
    bool empty = false;
    auto clip = [&](float w_row, float dw_dx, float inverse_dw_dx) {
      if (dw_dx > 0) {
        low = std::max(low, x0 + (kInside - w_row) * inverse_dw_dx - 1e-4f);
      } else if (dw_dx < 0) {
        high = std::min(high, x0 + (kInside - w_row) * inverse_dw_dx + 1e-4f);
      } else if (w_row < kInside) {
        empty = true;
      }
    };
    clip(wa_row, dwa_dx, inverse_dwa_dx);
    clip(wb_row, dwb_dx, inverse_dwb_dx);
    clip(wc_row, dwc_dx, inverse_dwc_dx);
    if (empty || low > high) continue;
    const int xs = static_cast<int>(std::ceil(low)), xe = static_cast<int>(std::floor(high));
    float* depth_row = depth_.data() + static_cast<size_t>(y) * width_;
    float* pass_row = pass_.data() + static_cast<size_t>(y) * width_;
    PixelDiscShares* shares_row = disc_shares_.data() + static_cast<size_t>(y) * width_;
    float wa = wa_row + (xs - x0) * dwa_dx;
    float wb = wb_row + (xs - x0) * dwb_dx;
    for (int x = xs; x <= xe; ++x, wa += dwa_dx, wb += dwb_dx) {
      const float wc = 1.0f - wa - wb;
      const float inverse_depth = wa * ia + wb * ib + wc * ic;
      if (inverse_depth <= depth_row[x]) continue;
      depth_row[x] = inverse_depth;
      // The fragment drawn last decides what the pixel shows.
      PixelDiscShares& shares = shares_row[x];
      shares = {};
      const float z = 1.0f / inverse_depth;
      float radiance = (wa * ra + wb * rb + wc * rc) * z;
      if (disc_count > 0) {
        // The surface point under this sample, perspective-correct: the line of sight through
        // it meets each disc's plane at t x point.
        const Eigen::Vector3f point = (wa * ia) * z * a.point_in_cam +
                                      (wb * ib) * z * b.point_in_cam +
                                      (wc * ic) * z * c.point_in_cam;
        for (int k = 0; k < disc_count; ++k) {
          const int d = discs[k];
          float t = 0;
          const float coverage = DiscShare(point, d, t);
          if (coverage <= 0 || (t - 1) * point.z() > kDiscSinkMm) continue;
          float disc_radiance = disc_radiance_dn_[d];
          if (disc_radiance < 0) {  // Matte: the skin's light and highlight, on its albedo.
            const float light =
                ((wa * ia) * a.light + (wb * ib) * b.light + (wc * ic) * c.light) * z;
            const float specular =
                ((wa * ia) * a.specular + (wb * ib) * b.specular + (wc * ic) * c.specular) * z;
            disc_radiance = light * disc_albedo_[d] + specular;
          }
          radiance += coverage * (disc_radiance - radiance);
          shares.Cover(d, coverage);
        }
      }
      pass_row[x] = radiance;
    }
  }
}

bool Rasterizer::IsFrontFace(const Eigen::Vector3i& triangle) const {
  const Vertex& a = vertices_[triangle[0]];
  const Vertex& b = vertices_[triangle[1]];
  const Vertex& c = vertices_[triangle[2]];
  if (!a.in_front || !b.in_front || !c.in_front) return false;
  // A back face: the geometric normal, oriented like the vertex normals (so the mesh's winding
  // does not matter), points away from the camera at the origin of the camera frame.
  Eigen::Vector3f normal = (b.point_in_cam - a.point_in_cam).cross(c.point_in_cam - a.point_in_cam);
  const Eigen::Vector3f vertex_normals = a.normal_in_cam + b.normal_in_cam + c.normal_in_cam;
  if (normal.dot(vertex_normals) < 0) normal = -normal;
  return normal.dot(a.point_in_cam) < 0;
}

void Rasterizer::DrawPass(const std::vector<const RenderMesh*>& meshes,
                          const std::vector<RenderDisc>& discs, const RenderLighting& lighting,
                          const Eigen::Vector2f& jitter_px, float weight) {
  jitter_ = jitter_px;
  for (int y = 0; y < height_; ++y) {
    background_[y] =
        lighting.background_top_dn + (lighting.background_bottom_dn - lighting.background_top_dn) *
                                         static_cast<float>(y) / std::max(1, height_ - 1);
  }
  // Outside the region the last pass drew, the buffers still hold the background and no depth:
  // only that region is reset, unless the background changed.
  if (lighting.background_top_dn != filled_background_top_ ||
      lighting.background_bottom_dn != filled_background_bottom_) {
    min_x_ = 0;
    min_y_ = 0;
    max_x_ = width_ - 1;
    max_y_ = height_ - 1;
    filled_background_top_ = lighting.background_top_dn;
    filled_background_bottom_ = lighting.background_bottom_dn;
  }
  ClearPass();
  discs_in_cam_.resize(discs.size());
  disc_radius_.resize(discs.size());
  disc_albedo_.resize(discs.size());
  disc_normals_in_cam_.resize(discs.size());
  disc_radiance_dn_.resize(discs.size());
  for (size_t d = 0; d < discs.size(); ++d) {
    const RenderDisc& disc = discs[d];
    discs_in_cam_[d] = cam_from_rig_rotation_ * disc.centre_in_rig + cam_from_rig_translation_;
    disc_normals_in_cam_[d] = cam_from_rig_rotation_ * disc.normal_in_rig;
    disc_radius_[d] = disc.radius_mm;
    disc_albedo_[d] = disc.albedo;
    // A retro-reflective disc is flat: one radiance for all of it, from the angle at its centre
    // (flat up to 60 deg from the normal, cos 60 = 0.5, then linear in the cosine to 0 at 90).
    // -1: matte, shaded per fragment.
    const float cosine = -disc_normals_in_cam_[d].dot(discs_in_cam_[d].normalized());
    disc_radiance_dn_[d] =
        disc.retro_dn > 0 ? disc.retro_dn * std::clamp(cosine / 0.5f, 0.0f, 1.0f) : -1.0f;
  }
  min_x_ = width_;
  min_y_ = height_;
  max_x_ = -1;
  max_y_ = -1;
  for (const RenderMesh* mesh : meshes) {
    ProjectMesh(*mesh, &lighting);
    const bool has_discs = !mesh->disc_begin.empty();
    for (size_t t = 0; t < mesh->triangles.size(); ++t) {
      const Eigen::Vector3i& triangle = mesh->triangles[t];
      const Vertex& a = vertices_[triangle[0]];
      const Vertex& b = vertices_[triangle[1]];
      const Vertex& c = vertices_[triangle[2]];
      if (!IsFrontFace(triangle)) continue;
      const int* disc_list = nullptr;
      int disc_count = 0;
      if (has_discs) {
        disc_list = mesh->disc_index.data() + mesh->disc_begin[t];
        disc_count = mesh->disc_begin[t + 1] - mesh->disc_begin[t];
      }
      RasterTriangle(a, b, c, disc_list, disc_count, 0);
    }
  }
  // Accumulate: the frame starts at zero, every pass adds weight * (its radiance).
  for (int y = 0; y < height_; ++y) {
    float* out = accumulated_.ptr<float>(y);
    const float* pass_row = pass_.data() + static_cast<size_t>(y) * width_;
    if (y < min_y_ || y > max_y_) {
      const float value = weight * background_[y];
      for (int x = 0; x < width_; ++x) out[x] += value;
      continue;
    }
    for (int x = 0; x < width_; ++x) out[x] += weight * pass_row[x];
  }
}

void Rasterizer::ClearPass() {
  if (max_x_ < min_x_) return;
  for (int y = min_y_; y <= max_y_; ++y) {
    float* pass_row = pass_.data() + static_cast<size_t>(y) * width_;
    float* depth_row = depth_.data() + static_cast<size_t>(y) * width_;
    std::fill(pass_row + min_x_, pass_row + max_x_ + 1, background_[y]);
    std::fill(depth_row + min_x_, depth_row + max_x_ + 1, 0.0f);
    PixelDiscShares* shares_row = disc_shares_.data() + static_cast<size_t>(y) * width_;
    std::fill(shares_row + min_x_, shares_row + max_x_ + 1, PixelDiscShares{});
  }
}

}  // namespace facecap
