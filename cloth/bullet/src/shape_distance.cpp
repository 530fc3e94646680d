#include "shape_distance.h"

#include <BulletCollision/CollisionShapes/btTriangleCallback.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace largesteps::bullet::detail {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

double clamp01(double value) {
  return std::clamp(value, 0.0, 1.0);
}

// The parameter s in [0, 1] of the point of segment a + s d nearest to `point`.
double nearestOnSegment(const Vector3& a, const Vector3& d, const Vector3& point) {
  const double lengthSquared = d.squaredNorm();
  if (lengthSquared <= 0.0) {
    return 0.0;
  }
  return clamp01((point - a).dot(d) / lengthSquared);
}

// Parameters (s, t) of the closest points of segments p + s dp and q + t dq (both in [0, 1]).
// Minimises |p + s dp - q - t dq|^2: for a fixed s the best t is a clamped projection, and the
// best s for the clamped t is again a projection; starting from the unconstrained optimum this
// settles in the two passes done here (the function is convex in (s, t)).
std::array<double, 2> closestBetweenSegments(const Vector3& p, const Vector3& dp, const Vector3& q,
                                             const Vector3& dq) {
  const Vector3 r = p - q;
  const double a = dp.squaredNorm();
  const double e = dq.squaredNorm();
  const double f = dq.dot(r);
  if (a <= 0.0 && e <= 0.0) {
    return {0.0, 0.0};
  }
  if (a <= 0.0) {
    return {0.0, clamp01(f / e)};
  }
  const double c = dp.dot(r);
  if (e <= 0.0) {
    return {clamp01(-c / a), 0.0};
  }
  const double b = dp.dot(dq);
  const double determinant = a * e - b * b;  // >= 0; zero for parallel segments
  double s = determinant > 1e-14 * a * e ? clamp01((b * f - c * e) / determinant) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = clamp01(-c / a);
  } else if (t > 1.0) {
    t = 1.0;
    s = clamp01((b - c) / a);
  }
  return {s, t};
}

// Any unit vector perpendicular to `axis` (0..2), for points on a sphere's centre or a capsule's
// axis where the nearest direction is not defined.
Vector3 perpendicularTo(int axis) {
  return Vector3::Unit((axis + 1) % 3);
}

// ---- analytic primitives, all in the part's own frame -------------------------------------

SurfacePoint boxPoint(const Vector3& halfExtents, const Vector3& q) {
  SurfacePoint result;
  const Vector3 clamped = q.cwiseMax(-halfExtents).cwiseMin(halfExtents);
  const Vector3 outside = q - clamped;
  const double outsideDistance = outside.norm();
  if (outsideDistance > 0.0) {
    result.distance = outsideDistance;
    result.point = clamped;
    result.normal = outside / outsideDistance;
    return result;
  }
  // Inside (or on the surface): the nearest face; ties go to the lowest axis, deterministic.
  int axis = 0;
  double depth = halfExtents[0] - std::abs(q[0]);
  for (int k = 1; k < 3; ++k) {
    const double faceDepth = halfExtents[k] - std::abs(q[k]);
    if (faceDepth < depth) {
      depth = faceDepth;
      axis = k;
    }
  }
  const double side = q[axis] < 0.0 ? -1.0 : 1.0;
  result.distance = -depth;
  result.point = q;
  result.point[axis] = side * halfExtents[axis];
  result.normal = side * Vector3::Unit(axis);
  return result;
}

// A ball of `radius` around the point `centre` (a sphere, or a capsule's nearest axis point).
SurfacePoint ballPoint(const Vector3& centre, double radius, const Vector3& q, int fallbackAxis) {
  SurfacePoint result;
  const Vector3 offset = q - centre;
  const double length = offset.norm();
  result.normal = length > 0.0 ? Vector3(offset / length) : perpendicularTo(fallbackAxis);
  result.distance = length - radius;
  result.point = centre + radius * result.normal;
  return result;
}

Vector3 capsuleAxisEnd(const ShapePart& part, double sign) {
  Vector3 end = Vector3::Zero();
  end[part.upAxis] = sign * part.halfHeight;
  return end;
}

SurfacePoint capsulePoint(const ShapePart& part, const Vector3& q) {
  Vector3 axisPoint = Vector3::Zero();
  axisPoint[part.upAxis] = std::clamp(q[part.upAxis], -part.halfHeight, part.halfHeight);
  return ballPoint(axisPoint, part.radius, q, part.upAxis);
}

// A sharp-rimmed cylinder: radial and axial excess over the side and the caps.
SurfacePoint cylinderPoint(const ShapePart& part, const Vector3& q) {
  const int axis = part.upAxis;
  Vector3 radial = q;
  radial[axis] = 0.0;
  const double radialLength = radial.norm();
  const Vector3 radialDirection =
      radialLength > 0.0 ? Vector3(radial / radialLength) : perpendicularTo(axis);
  const double side = q[axis] < 0.0 ? -1.0 : 1.0;
  const double overSide = radialLength - part.radius;          // m
  const double overCap = std::abs(q[axis]) - part.halfHeight;  // m
  SurfacePoint result;
  if (overSide > 0.0 || overCap > 0.0) {
    // Outside: the nearest point clamps the radial and the axial coordinates separately.
    result.point = std::min(radialLength, part.radius) * radialDirection;
    result.point[axis] = std::clamp(q[axis], -part.halfHeight, part.halfHeight);
    const Vector3 offset = q - result.point;
    result.distance = offset.norm();
    result.normal = offset / result.distance;
    return result;
  }
  if (overSide >= overCap) {  // nearer the side
    result.distance = overSide;
    result.point = part.radius * radialDirection;
    result.point[axis] = q[axis];
    result.normal = radialDirection;
  } else {  // nearer a cap
    result.distance = overCap;
    result.point = q;
    result.point[axis] = side * part.halfHeight;
    result.normal = side * Vector3::Unit(axis);
  }
  return result;
}

SurfacePoint planePoint(const ShapePart& part, const Vector3& q) {
  SurfacePoint result;
  result.distance = part.planeNormal.dot(q) - part.planeConstant;
  result.point = q - result.distance * part.planeNormal;
  result.normal = part.planeNormal;
  return result;
}

// ---- general convex shapes: Bullet's GJK, EPA when the point is inside ---------------------

bool convexClosest(const btConvexShape& probe, const btTransform& probePlacement,
                   const btConvexShape& convex, SurfacePoint& result) {
  btVoronoiSimplexSolver simplexSolver;
  btGjkEpaPenetrationDepthSolver penetrationSolver;
  btGjkPairDetector detector(&probe, &convex, &simplexSolver, &penetrationSolver);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = probePlacement;
  input.m_transformB.setIdentity();
  btPointCollector collector;
  detector.getClosestPoints(input, collector, nullptr);
  if (!collector.m_hasResult) {
    return false;
  }
  // Bullet's normal on B points from B (the shape) towards A (the probe): outward.
  result.distance = static_cast<double>(collector.m_distance);
  result.point = fromBullet(collector.m_pointInWorld);
  result.normal = fromBullet(collector.m_normalOnBInWorld).normalized();
  return true;
}

bool convexPoint(const ShapePart& part, const Vector3& q, SurfacePoint& result) {
  const btSphereShape point(0.0f);  // radius and margin zero: a point
  btTransform placement = btTransform::getIdentity();
  placement.setOrigin(toBullet(q));
  return convexClosest(point, placement, *static_cast<const btConvexShape*>(part.shape), result);
}

// ---- triangle meshes ----------------------------------------------------------------------

struct Triangle {
  std::array<Vector3, 3> corners;
  Vector3 normal;  // unit, (c1 - c0) x (c2 - c0) direction; zero for a degenerate triangle
};

Triangle makeTriangle(const btVector3* corners) {
  Triangle triangle{{fromBullet(corners[0]), fromBullet(corners[1]), fromBullet(corners[2])},
                    Vector3::Zero()};
  const Vector3 cross =
      (triangle.corners[1] - triangle.corners[0]).cross(triangle.corners[2] - triangle.corners[0]);
  const double length = cross.norm();
  if (length > 0.0) {
    triangle.normal = cross / length;
  }
  return triangle;
}

// Closest point of a triangle to q: the projection onto its plane when that lies inside the
// triangle, else the nearest of its three edges.
Vector3 closestOnTriangle(const Triangle& triangle, const Vector3& q) {
  const auto& c = triangle.corners;
  if (triangle.normal.squaredNorm() > 0.0) {
    const Vector3 projected = q - triangle.normal.dot(q - c[0]) * triangle.normal;
    bool inside = true;
    for (int k = 0; k < 3 && inside; ++k) {
      const Vector3& from = c[k];
      const Vector3& to = c[(k + 1) % 3];
      inside = (to - from).cross(projected - from).dot(triangle.normal) >= 0.0;
    }
    if (inside) {
      return projected;
    }
  }
  Vector3 best = c[0];
  double bestSquared = infinity;
  for (int k = 0; k < 3; ++k) {
    const Vector3 edge = c[(k + 1) % 3] - c[k];
    const Vector3 candidate = c[k] + nearestOnSegment(c[k], edge, q) * edge;
    const double squared = (q - candidate).squaredNorm();
    if (squared < bestSquared) {
      bestSquared = squared;
      best = candidate;
    }
  }
  return best;
}

// The nearest triangle to a point. Where several are equally near (the nearest point is on a
// shared edge or corner) the one facing the point most squarely decides inside or outside:
// for a closed outward-wound surface that is the face whose plane separates the point best.
class NearestTriangle final : public btTriangleCallback {
 public:
  explicit NearestTriangle(const Vector3& query) : query_(query) {}

  void processTriangle(btVector3* corners, int, int) override {
    const Triangle triangle = makeTriangle(corners);
    if (triangle.normal.squaredNorm() == 0.0) {
      return;
    }
    const Vector3 closest = closestOnTriangle(triangle, query_);
    const Vector3 offset = query_ - closest;
    const double squared = offset.squaredNorm();
    const double length = std::sqrt(squared);
    const double facing = length > 0.0 ? std::abs(triangle.normal.dot(offset)) / length : 1.0;
    const double tie = 1e-9 * bestSquared;
    if (!found_ || squared < bestSquared - tie ||
        (squared <= bestSquared + tie && facing > bestFacing_)) {
      found_ = true;
      bestSquared = squared;
      bestFacing_ = facing;
      bestPoint_ = closest;
      bestNormal_ = triangle.normal;
    }
  }

  bool found() const { return found_; }
  double distance() const { return std::sqrt(bestSquared); }

  SurfacePoint result() const {
    SurfacePoint surface;
    const Vector3 offset = query_ - bestPoint_;
    const double length = offset.norm();
    const bool inside = bestNormal_.dot(offset) < 0.0;
    surface.distance = inside ? -length : length;
    surface.point = bestPoint_;
    if (length > 1e-12) {
      surface.normal = inside ? Vector3(-offset / length) : Vector3(offset / length);
    } else {
      surface.normal = bestNormal_;
    }
    return surface;
  }

  double bestSquared = infinity;

 private:
  Vector3 query_;
  bool found_ = false;
  double bestFacing_ = 0.0;
  Vector3 bestPoint_ = Vector3::Zero();
  Vector3 bestNormal_ = Vector3::UnitY();
};

void searchMesh(const btConcaveShape& mesh, const Vector3& q, double range,
                btTriangleCallback& callback) {
  // Bullet's BVH works in float: widen the box by a little more than float rounding.
  const double slack = 1e-6 * (1.0 + q.cwiseAbs().maxCoeff());
  const Vector3 reach = Vector3::Constant(range + slack);
  mesh.processAllTriangles(&callback, toBullet(q - reach), toBullet(q + reach));
}

bool meshPoint(const ShapePart& part, const Vector3& q, double range, SurfacePoint& result) {
  const auto& mesh = *static_cast<const btConcaveShape*>(part.shape);
  if (std::isfinite(range)) {
    NearestTriangle nearest(q);
    searchMesh(mesh, q, range, nearest);
    if (!nearest.found() || nearest.distance() > range) {
      return false;
    }
    result = nearest.result();
    return true;
  }
  // Exact: grow a box search until it holds a triangle; every triangle within distance r of q
  // overlaps the box of half size r, so once the nearest found is within r it is the nearest.
  btVector3 boundsMin;
  btVector3 boundsMax;
  mesh.getAabb(btTransform::getIdentity(), boundsMin, boundsMax);
  const Vector3 low = fromBullet(boundsMin);
  const Vector3 high = fromBullet(boundsMax);
  const double farthest = (q - low).cwiseAbs().cwiseMax((q - high).cwiseAbs()).norm();
  double radius = std::max(1e-3, 0.02 * (high - low).norm());
  for (;;) {
    NearestTriangle nearest(q);
    searchMesh(mesh, q, radius, nearest);
    if (nearest.found()) {
      if (nearest.distance() <= radius) {
        result = nearest.result();
        return true;
      }
      radius = nearest.distance();  // the nearest is within this: one more search is exact
      continue;
    }
    if (radius > farthest) {
      return false;  // no triangles at all
    }
    radius *= 4.0;
  }
}

// Whether segment a-b crosses a triangle (touching counts; lying in its plane does not).
bool crossesTriangle(const Triangle& triangle, const Vector3& a, const Vector3& b) {
  const auto& c = triangle.corners;
  const double sideA = triangle.normal.dot(a - c[0]);
  const double sideB = triangle.normal.dot(b - c[0]);
  if ((sideA > 0.0 && sideB > 0.0) || (sideA < 0.0 && sideB < 0.0) || sideA == sideB) {
    return false;
  }
  const Vector3 hit = a + (sideA / (sideA - sideB)) * (b - a);
  for (int k = 0; k < 3; ++k) {
    if ((c[(k + 1) % 3] - c[k]).cross(hit - c[k]).dot(triangle.normal) < 0.0) {
      return false;
    }
  }
  return true;
}

class SegmentCrossing final : public btTriangleCallback {
 public:
  SegmentCrossing(const Vector3& a, const Vector3& b) : a_(a), b_(b) {}
  void processTriangle(btVector3* corners, int, int) override {
    if (crosses) {
      return;
    }
    const Triangle triangle = makeTriangle(corners);
    if (triangle.normal.squaredNorm() > 0.0) {
      crosses = crossesTriangle(triangle, a_, b_);
    }
  }
  bool crosses = false;

 private:
  Vector3 a_;
  Vector3 b_;
};

// Minimises the signed distance along a segment by bisection on the sign of its slope
// normal . (b - a); the signed distance of a convex solid is convex along any line, so the
// slope is non-decreasing and this converges to the minimum (to 1e-15 in s).
template <typename PointQuery>
SegmentPoint minimiseAlongSegment(const Vector3& a, const Vector3& b, PointQuery query) {
  const Vector3 d = b - a;
  SegmentPoint result;
  const SurfacePoint start = query(a);
  if (start.normal.dot(d) >= 0.0) {
    result.s = 0.0;
    result.surface = start;
    return result;
  }
  const SurfacePoint end = query(b);
  if (end.normal.dot(d) <= 0.0) {
    result.s = 1.0;
    result.surface = end;
    return result;
  }
  double low = 0.0;
  double high = 1.0;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double middle = 0.5 * (low + high);
    if (query(a + middle * d).normal.dot(d) < 0.0) {
      low = middle;
    } else {
      high = middle;
    }
  }
  result.s = 0.5 * (low + high);
  result.surface = query(a + result.s * d);
  return result;
}

SurfacePoint toWorld(const Pose& pose, const SurfacePoint& local) {
  SurfacePoint world = local;
  world.point = pose.toWorld(local.point);
  world.normal = pose.rotation * local.normal;
  return world;
}

}  // namespace

Vector3 fromBullet(const btVector3& v) {
  return Vector3(static_cast<double>(v.x()), static_cast<double>(v.y()),
                 static_cast<double>(v.z()));
}

btVector3 toBullet(const Vector3& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}

Matrix3 fromBullet(const btMatrix3x3& matrix) {
  Matrix3 result;
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column) {
      result(row, column) = static_cast<double>(matrix[row][column]);
    }
  }
  return result;
}

Pose fromBullet(const btTransform& transform) {
  Pose pose;
  pose.rotation = fromBullet(transform.getBasis());
  pose.translation = fromBullet(transform.getOrigin());
  return pose;
}

btTransform toBullet(const Pose& pose) {
  const Matrix3& r = pose.rotation;
  const auto f = [](double value) { return static_cast<btScalar>(value); };
  const btMatrix3x3 basis(f(r(0, 0)), f(r(0, 1)), f(r(0, 2)), f(r(1, 0)), f(r(1, 1)), f(r(1, 2)),
                          f(r(2, 0)), f(r(2, 1)), f(r(2, 2)));
  return btTransform(basis, toBullet(pose.translation));
}

bool collectParts(const btCollisionShape* shape, const Pose& placement,
                  std::vector<ShapePart>& parts) {
  if (shape == nullptr) {
    return false;
  }
  ShapePart part;
  part.shape = shape;
  part.placement = placement;
  switch (shape->getShapeType()) {
    case STATIC_PLANE_PROXYTYPE: {
      const auto* plane = static_cast<const btStaticPlaneShape*>(shape);
      part.kind = ShapeKind::plane;
      part.planeNormal = fromBullet(plane->getPlaneNormal()).normalized();
      part.planeConstant = static_cast<double>(plane->getPlaneConstant());
      break;
    }
    case BOX_SHAPE_PROXYTYPE:
      part.kind = ShapeKind::box;
      part.halfExtents =
          fromBullet(static_cast<const btBoxShape*>(shape)->getHalfExtentsWithMargin());
      break;
    case SPHERE_SHAPE_PROXYTYPE:
      part.kind = ShapeKind::sphere;
      part.radius = static_cast<double>(static_cast<const btSphereShape*>(shape)->getRadius());
      break;
    case CAPSULE_SHAPE_PROXYTYPE: {
      const auto* capsule = static_cast<const btCapsuleShape*>(shape);
      part.kind = ShapeKind::capsule;
      part.radius = static_cast<double>(capsule->getRadius());
      part.halfHeight = static_cast<double>(capsule->getHalfHeight());
      part.upAxis = capsule->getUpAxis();
      break;
    }
    case CYLINDER_SHAPE_PROXYTYPE: {
      const auto* cylinder = static_cast<const btCylinderShape*>(shape);
      part.kind = ShapeKind::cylinder;
      part.upAxis = cylinder->getUpAxis();
      part.radius = static_cast<double>(cylinder->getRadius());
      part.halfHeight = static_cast<double>(cylinder->getHalfExtentsWithMargin()[part.upAxis]);
      break;
    }
    case TRIANGLE_MESH_SHAPE_PROXYTYPE:
    case SCALED_TRIANGLE_MESH_SHAPE_PROXYTYPE:
    case MULTIMATERIAL_TRIANGLE_MESH_PROXYTYPE:
      part.kind = ShapeKind::mesh;
      break;
    case COMPOUND_SHAPE_PROXYTYPE: {
      const auto* compound = static_cast<const btCompoundShape*>(shape);
      bool complete = true;
      for (int child = 0; child < compound->getNumChildShapes(); ++child) {
        complete =
            collectParts(compound->getChildShape(child),
                         placement * fromBullet(compound->getChildTransform(child)), parts) &&
            complete;
      }
      return complete;
    }
    default:
      if (!shape->isConvex()) {
        return false;
      }
      part.kind = ShapeKind::convex;
      break;
  }
  parts.push_back(part);
  return true;
}

bool pointDistance(const ShapePart& part, const Pose& pose, const Vector3& point, double range,
                   SurfacePoint& result) {
  if (part.kind == ShapeKind::sphere) {  // the commonest obstacle needs no rotation
    result = ballPoint(pose.translation, part.radius, point, 1);
    return true;
  }
  const Vector3 q = pose.toLocal(point);
  SurfacePoint local;
  switch (part.kind) {
    case ShapeKind::plane:
      local = planePoint(part, q);
      break;
    case ShapeKind::box:
      local = boxPoint(part.halfExtents, q);
      break;
    case ShapeKind::sphere:  // handled above
    case ShapeKind::capsule:
      local = capsulePoint(part, q);
      break;
    case ShapeKind::cylinder:
      local = cylinderPoint(part, q);
      break;
    case ShapeKind::mesh:
      if (!meshPoint(part, q, range, local)) {
        return false;
      }
      break;
    case ShapeKind::convex:
      if (!convexPoint(part, q, local)) {
        return false;
      }
      break;
  }
  result = toWorld(pose, local);
  return true;
}

bool segmentDistance(const ShapePart& part, const Pose& pose, const Vector3& a, const Vector3& b,
                     SegmentPoint& result) {
  const Vector3 localA = pose.toLocal(a);
  const Vector3 localB = pose.toLocal(b);
  const Vector3 d = localB - localA;
  SegmentPoint local;
  switch (part.kind) {
    case ShapeKind::plane:
    case ShapeKind::mesh:
      return false;
    case ShapeKind::sphere:
      local.s = nearestOnSegment(localA, d, Vector3::Zero());
      local.surface = ballPoint(Vector3::Zero(), part.radius, localA + local.s * d, 1);
      break;
    case ShapeKind::capsule: {
      const Vector3 axisStart = capsuleAxisEnd(part, -1.0);
      const Vector3 axis = capsuleAxisEnd(part, 1.0) - axisStart;
      const auto [s, t] = closestBetweenSegments(localA, d, axisStart, axis);
      local.s = s;
      local.surface = ballPoint(axisStart + t * axis, part.radius, localA + s * d, part.upAxis);
      break;
    }
    case ShapeKind::box:
      local = minimiseAlongSegment(
          localA, localB, [&part](const Vector3& q) { return boxPoint(part.halfExtents, q); });
      break;
    case ShapeKind::cylinder:
      local = minimiseAlongSegment(localA, localB,
                                   [&part](const Vector3& q) { return cylinderPoint(part, q); });
      break;
    case ShapeKind::convex: {
      btBU_Simplex1to4 segment(toBullet(localA), toBullet(localB));
      segment.setMargin(0.0f);
      if (!convexClosest(segment, btTransform::getIdentity(),
                         *static_cast<const btConvexShape*>(part.shape), local.surface)) {
        return false;
      }
      // The witness on the segment is the surface point moved by the signed distance.
      const Vector3 onSegment = local.surface.point + local.surface.distance * local.surface.normal;
      local.s = nearestOnSegment(localA, d, onSegment);
      break;
    }
  }
  result.s = local.s;
  result.surface = toWorld(pose, local.surface);
  return true;
}

bool segmentPenetrates(const ShapePart& part, const Pose& pose, const Vector3& a, const Vector3& b,
                       double depth, double range) {
  const Vector3 localA = pose.toLocal(a);
  const Vector3 localB = pose.toLocal(b);
  switch (part.kind) {
    case ShapeKind::plane:
      return std::min(planePoint(part, localA).distance, planePoint(part, localB).distance) <
             -depth;
    case ShapeKind::box: {
      // Slab test against the box shrunk by `depth`: the open parameter interval of the
      // segment inside it must be non-empty.
      const Vector3 inner = part.halfExtents - Vector3::Constant(depth);
      if ((inner.array() <= 0.0).any()) {
        return false;
      }
      const Vector3 d = localB - localA;
      double enter = 0.0;
      double leave = 1.0;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(d[k]) < 1e-300) {
          if (std::abs(localA[k]) >= inner[k]) {
            return false;
          }
          continue;
        }
        double t0 = (-inner[k] - localA[k]) / d[k];
        double t1 = (inner[k] - localA[k]) / d[k];
        if (t0 > t1) {
          std::swap(t0, t1);
        }
        enter = std::max(enter, t0);
        leave = std::min(leave, t1);
        if (enter >= leave) {
          return false;
        }
      }
      return true;
    }
    case ShapeKind::sphere:
    case ShapeKind::capsule:
    case ShapeKind::cylinder:
    case ShapeKind::convex: {
      SegmentPoint nearest;
      return segmentDistance(part, pose, a, b, nearest) && nearest.surface.distance < -depth;
    }
    case ShapeKind::mesh: {
      const auto& mesh = *static_cast<const btConcaveShape*>(part.shape);
      SegmentCrossing crossing(localA, localB);
      const double slack = 1e-6 * (1.0 + localA.cwiseAbs().maxCoeff());
      const Vector3 low = localA.cwiseMin(localB) - Vector3::Constant(slack);
      const Vector3 high = localA.cwiseMax(localB) + Vector3::Constant(slack);
      mesh.processAllTriangles(&crossing, toBullet(low), toBullet(high));
      if (crossing.crosses) {
        return true;
      }
      SurfacePoint surface;
      return meshPoint(part, localA, range, surface) && surface.distance < -depth;
    }
  }
  return false;
}

}  // namespace largesteps::bullet::detail
