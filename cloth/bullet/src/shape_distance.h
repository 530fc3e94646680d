#pragma once
// Signed distances from points and segments to Bullet collision shapes, in double precision
// (this Bullet is built with float btScalar; its shapes' dimensions and poses are read once and
// everything after that is double). Private to largesteps_cloth_bullet.
//
// Which surface: the shape's geometric surface as the user described it.
//  - btBoxShape: getHalfExtentsWithMargin(), the half extents given to the constructor (times
//    the local scaling). Bullet shrinks its internal box by the margin and adds the margin back
//    as rounding, so WithMargin is the user's box; its corners are taken sharp here.
//  - btSphereShape, btCapsuleShape: getRadius() and getHalfHeight() (Bullet's margin is the
//    radius itself, so there is nothing to add), the capsule along getUpAxis().
//  - btCylinderShape (and X, Z): a sharp-rimmed cylinder of getRadius() and the half extent
//    with margin along getUpAxis() (Bullet rounds the rims by the margin; not here).
//  - btStaticPlaneShape: n . x = constant in the body frame, n out of the solid half-space.
//  - other btConvexShape: the surface Bullet's own collision uses (GJK with the shape's margin),
//    which for hulls and cones lies `margin` outside the points: give such a shape a small
//    margin when the cloth must lie on the points themselves. GJK is float: about 1e-5 m
//    outside; inside, EPA's polytope makes the normal of a curved surface a few degrees off.
//  - triangle meshes (btBvhTriangleMeshShape, btScaledBvhTriangleMeshShape): the triangles as
//    they are, assumed to form a closed surface wound counter-clockwise seen from outside, so a
//    point behind the nearest triangle is inside. Only triangles within a search range are
//    looked at (the mesh's own BVH); a point farther than the range is "not near".
//  - btCompoundShape: its children, recursively; the distance is the smallest over children.

#include <btBulletCollisionCommon.h>

#include <limits>
#include <vector>

#include "largesteps/cloth/types.h"

namespace largesteps::bullet::detail {

using cloth::Matrix3;
using cloth::Vector3;

// A rigid placement: world = rotation * local + translation (m).
struct Pose {
  Matrix3 rotation = Matrix3::Identity();
  Vector3 translation = Vector3::Zero();

  Vector3 toWorld(const Vector3& local) const { return rotation * local + translation; }
  Vector3 toLocal(const Vector3& world) const {
    return rotation.transpose() * (world - translation);
  }
  Pose operator*(const Pose& child) const {
    return Pose{rotation * child.rotation, rotation * child.translation + translation};
  }
};

Vector3 fromBullet(const btVector3& v);
btVector3 toBullet(const Vector3& v);
Matrix3 fromBullet(const btMatrix3x3& matrix);
Pose fromBullet(const btTransform& transform);
btTransform toBullet(const Pose& pose);

// The nearest point of a surface to a query point (or segment), world frame.
struct SurfacePoint {
  double distance = std::numeric_limits<double>::infinity();  // signed, m, < 0 inside
  Vector3 point = Vector3::Zero();                            // on the surface, m
  Vector3 normal = Vector3::UnitY();                          // unit, out of the solid
};

enum class ShapeKind { plane, box, sphere, capsule, cylinder, mesh, convex };

// One primitive of an obstacle's shape (a compound is flattened into its leaves).
struct ShapePart {
  ShapeKind kind = ShapeKind::sphere;
  const btCollisionShape* shape = nullptr;  // not owned
  Pose placement;  // of the part in the body frame: compound child transforms, else identity
  Vector3 halfExtents = Vector3::Zero();   // box, m
  Vector3 planeNormal = Vector3::UnitY();  // plane, unit, body frame
  double planeConstant = 0.0;              // plane, m
  double radius = 0.0;                     // sphere, capsule and cylinder, m
  double halfHeight = 0.0;  // capsule: half its axis segment; cylinder: half its length, m
  int upAxis = 1;           // capsule and cylinder axis, 0..2
};

// Appends the primitives of `shape` placed at `placement` in the body frame. Returns false when
// some part is of a kind not supported (heightfields, soft shapes, ...); those are left out.
bool collectParts(const btCollisionShape* shape, const Pose& placement,
                  std::vector<ShapePart>& parts);

// Whether segment queries (edge springs) apply: the convex kinds.
inline bool hasSegmentQuery(ShapeKind kind) {
  return kind != ShapeKind::plane && kind != ShapeKind::mesh;
}

// Signed distance, closest surface point and outward normal of `point` (world, m) to a part
// whose world pose is `pose`. `range` (m) bounds the search of meshes: false when no triangle
// lies within it (infinite range: the exact nearest triangle, false only for an empty mesh).
// Always true for the other kinds.
bool pointDistance(const ShapePart& part, const Pose& pose, const Vector3& point, double range,
                   SurfacePoint& result);

// The point a + s (b - a), s in [0, 1], of a segment with the smallest signed distance to a
// convex part, and that distance. Exact for spheres, capsules, cylinders and boxes (the signed
// distance of a convex solid is convex along a line), GJK/EPA for other convex shapes. False for
// planes and meshes.
struct SegmentPoint {
  double s = 0.0;
  SurfacePoint surface;
};
bool segmentDistance(const ShapePart& part, const Pose& pose, const Vector3& a, const Vector3& b,
                     SegmentPoint& result);

// Whether some point of the segment lies deeper than `depth` (m, >= 0) inside the part. For a
// mesh: the segment crosses a triangle, or `a` is inside within `range` (m) of the surface.
bool segmentPenetrates(const ShapePart& part, const Pose& pose, const Vector3& a, const Vector3& b,
                       double depth, double range);

}  // namespace largesteps::bullet::detail
