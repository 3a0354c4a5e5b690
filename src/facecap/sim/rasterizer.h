#pragma once

// A software rasteriser for triangle meshes seen through facecap's full camera model (pinhole
// plus OpenCV distortion). Written here rather than taken from OpenGL because the images must
// be identical bytes on every machine for a seed and must follow the lens model exactly: every
// vertex is projected with the camera's distortion, and triangles larger than kMaxEdgePx on
// screen are subdivided (3-D midpoints, projected again) so that edges bent by the lens are
// followed too.
//
// Per pass: depth buffer (inverse depth), back faces culled with the geometric normal oriented
// by the vertex normals, Gouraud-interpolated Lambert + ambient + Blinn-Phong shading
// interpolated perspective-correctly, marker discs tested per fragment where the fragment's
// line of sight meets the disc's plane (so they come out as ellipses when slanted and are
// hidden by whatever lies in front). Several passes with sub-pixel jitter and sub-frame times are
// averaged: anti-aliasing and motion blur at once.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "facecap/camera/camera.h"

namespace facecap {

// A marker: a flat disc of radius_mm at centre_in_rig, in the plane through it with normal
// normal_in_rig (unit, out of the skin), as a sticker lies on the skin. It shows on the surface
// fragments of the triangles it is assigned to (AssignDiscsToTriangles) where the pixel's line of
// sight meets the disc's plane within the radius, not behind that fragment by more than
// kDiscSinkMm; so its image is the projection of the flat disc, and its centroid that of the
// centre, also on the ridge of the nose (a disc draped over a ridge would show its near flank and
// hide the far one, shifting its image by up to a pixel from the projected centre). The truth
// (marker_visibility.h) reads from the rasteriser how much of it each pass drew.
struct RenderDisc {
  Eigen::Vector3f centre_in_rig;
  float radius_mm = 3;
  Eigen::Vector3f normal_in_rig = Eigen::Vector3f::UnitZ();
  float albedo = 1.0f;  // A matte disc, lit like the skin around it (retro_dn = 0).
  // A retro-reflective disc, the usual optical-capture marker: it sends the light of a ring light
  // at the lens back to that camera, with this radiance, the same over the whole disc up to 60 deg
  // between its normal and the line of sight and falling to 0 at 90 deg. The scene light does not
  // reach the image, as with real retro-reflective sheeting, whose return dwarfs the diffuse
  // light. 0: a matte disc.
  float retro_dn = 0;
};

struct RenderMesh {
  std::vector<Eigen::Vector3f> positions_in_rig;
  std::vector<Eigen::Vector3f> normals_in_rig;  // Unit, pointing out of the surface.
  std::vector<float> albedo;                    // Per vertex, 0..1.
  std::vector<float> gloss;                     // Specular strength per vertex (0 = matte).
  std::vector<Eigen::Vector3i> triangles;
  // Discs that may touch triangle t: disc_index[disc_begin[t] .. disc_begin[t + 1]) index the
  // disc list passed to the rasteriser. Empty disc_begin: no discs on this mesh.
  std::vector<int> disc_begin;
  std::vector<int> disc_index;
};

// Fills mesh.disc_begin / disc_index: triangle t may show disc d when a vertex of t lies within
// radius + margin_mm of d's centre. Done once on the neutral mesh; the margin covers the motion of
// the surface under the disc during the performance.
void AssignDiscsToTriangles(const std::vector<RenderDisc>& discs, float margin_mm,
                            RenderMesh& mesh);

struct RenderLighting {
  float white_dn = 230;  // Radiance of albedo 1 facing the light fully.
  float ambient = 0.3f;  // Share of light from everywhere.
  Eigen::Vector3f to_light_in_rig = Eigen::Vector3f(-0.3f, -0.8f, -1.0f).normalized();
  float specular_exponent = 40;
  float background_top_dn = 60;
  float background_bottom_dn = 40;
};

class Rasterizer {
 public:
  static constexpr float kMaxEdgePx = 24;
  // How far a disc's plane may lie behind the skin drawn at a pixel and still show there: skin
  // that bulges over a flat sticker in a hollow (an eye's corner) by less than this is taken to
  // be pressed under it.
  static constexpr float kDiscSinkMm = 1.0f;

  explicit Rasterizer(const Camera& camera);

  // Starts a frame: the accumulated radiance is cleared.
  void BeginFrame();
  // Draws one pass: meshes (with their discs) as they are at this pass's time, shifted by
  // `jitter_px` (sub-pixel sample offset), added to the frame with `weight`. The passes' weights
  // should sum to 1.
  void DrawPass(const std::vector<const RenderMesh*>& meshes, const std::vector<RenderDisc>& discs,
                const RenderLighting& lighting, const Eigen::Vector2f& jitter_px, float weight);
  // Radiance (CV_32FC1, DN) accumulated since BeginFrame().
  const cv::Mat& radiance() const { return accumulated_; }

  // Inverse depth (1/z in the camera, 0 where nothing was drawn) of the last pass drawn, kept
  // until the next pass: with zero jitter, what the teeth's seen area is judged against.
  float InverseDepthAt(int x, int y) const { return depth_[y * width_ + x]; }
  // The share of pixel (x, y) that disc `disc` (an index into the last pass's discs) covers in
  // the image of the last pass: 0 where something in front hides it, where the skin it is drawn
  // on is not there, or where a disc drawn after it covers it.
  float DrawnDiscShareAt(int x, int y, int disc) const;
  // The share it would cover there with nothing in front of it and its whole plane drawn; also
  // for pixels outside the image. Over the disc's image this sums to its full area, against which
  // the drawn shares tell how much of it is seen.
  float UnoccludedDiscShareAt(int x, int y, int disc) const;

  const Camera& camera() const { return camera_; }

 private:
  // What a pixel shows of the discs: the two that cover most of it, with their shares after the
  // discs drawn over them (at most two discs meet at a pixel where markers touch).
  struct PixelDiscShares {
    int disc[2] = {-1, -1};
    float share[2] = {0, 0};
    // Disc `disc` drawn over what the pixel shows, covering `coverage` of it.
    void Cover(int disc, float coverage);
  };
  // A vertex in the camera frame with its shading, and where it lands on screen.
  struct Vertex {
    Eigen::Vector3f point_in_cam;
    Eigen::Vector3f normal_in_cam;
    float radiance = 0;  // Shaded skin radiance, DN.
    float light = 0;     // Light arriving (DN for albedo 1): shades the matte discs.
    float specular = 0;  // Specular radiance, DN (also on the matte discs).
    float x = 0, y = 0, inverse_depth = 0;
    bool in_front = false;
  };
  // Camera-frame positions, shading (when lighting is given) and screen positions.
  void ProjectMesh(const RenderMesh& mesh, const RenderLighting* lighting);
  void RasterTriangle(const Vertex& a, const Vertex& b, const Vertex& c, const int* discs,
                      int disc_count, int depth);
  Vertex Project(const Eigen::Vector3f& point_in_cam) const;
  // The share of the pixel whose line of sight runs through point_in_cam (any point on it) that
  // disc d covers, with nothing in front; sets t, where that line meets the disc's plane at
  // t x point_in_cam. 0 for a disc seen from behind.
  float DiscShare(const Eigen::Vector3f& point_in_cam, int d, float& t) const;
  // How many millimetres the line of sight's meeting with a disc's plane moves away from the
  // disc's centre per pixel of image motion across the rim, at the sample whose line of sight
  // through point_in_cam meets the plane at t x point_in_cam, from_centre away from the centre.
  float RimMillimetresPerPixel(const Eigen::Vector3f& point_in_cam,
                               const Eigen::Vector3f& normal_in_cam,
                               const Eigen::Vector3f& from_centre, float t) const;
  void ClearPass();
  bool IsFrontFace(const Eigen::Vector3i& triangle) const;

  Camera camera_;
  int width_, height_;
  float fx_, fy_, cx_, cy_, k1_, k2_, p1_, p2_, k3_;
  Eigen::Matrix3f cam_from_rig_rotation_;
  Eigen::Vector3f cam_from_rig_translation_;
  Eigen::Vector2f jitter_{0, 0};

  std::vector<float> depth_;                  // Inverse depth of the current pass.
  std::vector<float> pass_;                   // Radiance of the current pass.
  std::vector<PixelDiscShares> disc_shares_;  // Of the current pass.
  std::vector<float> background_;             // Per row.
  cv::Mat accumulated_;
  std::vector<Vertex> vertices_;  // Projected vertices of the mesh being drawn.
  std::vector<Eigen::Vector3f> discs_in_cam_;
  std::vector<Eigen::Vector3f> disc_normals_in_cam_;
  std::vector<float> disc_radius_, disc_albedo_, disc_radiance_dn_;
  // Background the pass buffer was last filled with outside the drawn region.
  float filled_background_top_ = -1, filled_background_bottom_ = -1;
  // Region touched by the current pass (for clearing and accumulation).
  int min_x_, min_y_, max_x_, max_y_;
};

}  // namespace facecap
