#pragma once
// What the particle and edge tests cannot see: a point of a body that pokes into a cloth
// triangle between its three particles and its three edges, the corner of a box under a
// large triangle, or a small sphere or a rod's end (a smooth surface dips into a triangle by
// about L^2 / 8r between particles a margin out, more than the margin when r < L^2 / 8
// thickness for edges of length L). A step whose triangle passes over such a point, relative to
// the body, is a crossing (halved). Nothing holds a triangle a point rests in yet: springs on the
// three particles were tried and tore the tablecloth at the table's corners (README, "Contact").
// Private to largesteps_cloth_bullet.

#include <array>
#include <vector>

#include "shape_distance.h"

namespace largesteps::bullet::detail {

// A point of a body's surface, or the centre of a ball of `radius` whose surface is the body's
// there. `centre` lies inside the body: the cloth's side of a triangle is the one away from it.
struct FacePoint {
  Vector3 point = Vector3::Zero();   // m, world
  Vector3 centre = Vector3::Zero();  // m, world, inside the body
  double radius = 0.0;               // m; 0 for a box's corner
};

// The face points of a part at `pose`: a box's eight corners; a sphere's centre and a capsule's
// two axis ends when the radius is below longestEdge^2 / (8 thickness). None for other kinds.
void facePoints(const ShapePart& part, const Pose& pose, double longestEdge, double thickness,
                std::vector<FacePoint>& points);

// A face point against the interior of the triangle a b c.
struct FaceContact {
  std::array<double, 3> weights{};    // barycentric coordinates of the nearest triangle point
  Vector3 normal = Vector3::UnitY();  // unit, the triangle's normal towards the cloth's side
  double gap = 0.0;                   // m, from the body's surface to the triangle
};

// Whether the point projects into the triangle's interior, each barycentric coordinate above
// `margin` (nearer an edge the edge and particle contacts take it); fills `contact` then.
bool faceContact(const FacePoint& point, const Vector3& a, const Vector3& b, const Vector3& c,
                 double margin, FaceContact& contact);

}  // namespace largesteps::bullet::detail
