#pragma once

// Plane polygons for the knowledge-based recovery of eye and mouth markers (NOTES.md 4.3),
// which works on marker positions projected onto the face frame's x-y plane.

#include <Eigen/Core>
#include <span>
#include <vector>

namespace facecap {

// The projection of a face-frame point onto the face frame's x-y plane (x toward the subject's
// left, y up), seen from the front (from +z): drops z. Counter-clockwise there means turning
// from +x toward +y.
inline Eigen::Vector2d ProjectOntoFacePlane(const Eigen::Vector3d& point_in_face) {
  return point_in_face.head<2>();
}

// Twice the signed area (shoelace formula) of the polygon with `vertices` in order: positive
// when counter-clockwise.
double TwiceSignedArea(std::span<const Eigen::Vector2d> vertices);

// Sum of the side lengths of the closed polygon with `vertices` in order.
double PolygonPerimeter(std::span<const Eigen::Vector2d> vertices);

// True when the vertices, in order, form a strictly convex simple polygon of at least 3
// vertices, in either orientation: every turn has the same sign and is not zero, and the turns
// add up to one full turn (which rules out self-intersecting stars such as a pentagram).
bool IsConvexPolygon(std::span<const Eigen::Vector2d> vertices);

// The angle (radians, in [0, pi]) at each vertex between its two neighbours: for a convex
// polygon, its interior angles.
std::vector<double> InteriorAngles(std::span<const Eigen::Vector2d> vertices);

}  // namespace facecap
