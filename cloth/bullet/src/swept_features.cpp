#include "swept_features.h"

#include <algorithm>
#include <cmath>

namespace largesteps::bullet::detail {
namespace {

// Whether the coplanar segments a b and p q share a point, within `tolerance` (m): the closest
// points of the two lines, each inside its segment.
bool coplanarSegmentsMeet(const Vector3& a, const Vector3& b, const Vector3& p, const Vector3& q,
                          double tolerance) {
  const Vector3 u = b - a, v = q - p, w = a - p;
  const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), uw = u.dot(w), vw = v.dot(w);
  const double denominator = uu * vv - uv * uv;
  if (!(denominator > 1e-12 * uu * vv))
    return false;  // parallel: the ends' own tests see such an edge
  const double s = (uv * vw - vv * uw) / denominator;  // along a b
  const double t = (uu * vw - uv * uw) / denominator;  // along p q
  if (s < 0.0 || s > 1.0 || t < 0.0 || t > 1.0)
    return false;
  return ((a + s * u) - (p + t * v)).norm() <= tolerance;
}

}  // namespace

void featureSegments(const ShapePart& part, const Pose& pose,
                     std::vector<std::pair<Vector3, Vector3>>& segments) {
  switch (part.kind) {
    case ShapeKind::capsule:
    case ShapeKind::cylinder: {
      Vector3 axis = Vector3::Zero();
      axis[part.upAxis] = part.halfHeight;
      segments.emplace_back(pose.toWorld(-axis), pose.toWorld(axis));
      return;
    }
    case ShapeKind::box: {
      const Vector3& e = part.halfExtents;
      // The edges along each axis: the other two coordinates at their four sign pairs.
      for (int axis = 0; axis < 3; ++axis) {
        const int first = (axis + 1) % 3, second = (axis + 2) % 3;
        for (const double one : {-1.0, 1.0}) {
          for (const double two : {-1.0, 1.0}) {
            Vector3 low, high;
            low[axis] = -e[axis];
            high[axis] = e[axis];
            low[first] = high[first] = one * e[first];
            low[second] = high[second] = two * e[second];
            segments.emplace_back(pose.toWorld(low), pose.toWorld(high));
          }
        }
      }
      return;
    }
    default:
      return;
  }
}

double reachRadius(const ShapePart& part) {
  double own = 0.0;  // m, about the part's own origin
  switch (part.kind) {
    case ShapeKind::plane:
      return 0.0;
    case ShapeKind::sphere:
      own = part.radius;
      break;
    case ShapeKind::capsule:
      own = part.radius + part.halfHeight;
      break;
    case ShapeKind::cylinder:
      own = std::hypot(part.radius, part.halfHeight);
      break;
    case ShapeKind::box:
      own = part.halfExtents.norm();
      break;
    case ShapeKind::mesh:
    case ShapeKind::convex: {
      btVector3 centre;
      btScalar radius = 0;
      if (part.shape != nullptr) part.shape->getBoundingSphere(centre, radius);
      own = double(radius) + (part.shape != nullptr ? fromBullet(centre).norm() : 0.0);
      break;
    }
  }
  return own + part.placement.translation.norm();
}

bool edgeMeetsSegment(const Vector3& a0, const Vector3& b0, const Vector3& a1, const Vector3& b1,
                      const Vector3& p, const Vector3& q) {
  const Vector3 d = q - p;
  const Vector3 e0 = b0 - a0, de = (b1 - a1) - e0;
  const Vector3 w0 = a0 - p, dw = a1 - a0;
  // f(t) = ((e0 + t de) x d) . (w0 + t dw) = c0 + c1 t + c2 t^2.
  const Vector3 n0 = e0.cross(d), dn = de.cross(d);
  const double c0 = n0.dot(w0), c1 = dn.dot(w0) + n0.dot(dw), c2 = dn.dot(dw);
  const double scale = std::max({e0.norm(), (b1 - a1).norm(), d.norm(), w0.norm(), 1e-12});
  const double tolerance = 1e-9 * scale;
  double roots[2];
  int count = 0;
  if (std::abs(c2) > 1e-14 * (std::abs(c0) + std::abs(c1) + std::abs(c2))) {
    const double discriminant = c1 * c1 - 4.0 * c2 * c0;
    if (discriminant < 0.0)
      return false;
    // The numerically stable pair of roots.
    const double root = std::sqrt(discriminant);
    const double half = -0.5 * (c1 + std::copysign(root, c1));
    roots[count++] = half / c2;
    if (half != 0.0)
      roots[count++] = c0 / half;
  } else if (c1 != 0.0) {
    roots[count++] = -c0 / c1;
  } else {
    return false;  // coplanar throughout, or never: the ends' own tests see such an edge
  }
  for (int k = 0; k < count; ++k) {
    const double t = roots[k];
    if (!(t >= 0.0 && t <= 1.0))
      continue;
    const Vector3 a = a0 + t * dw, b = b0 + t * ((b1 - b0));
    if (coplanarSegmentsMeet(a, b, p, q, tolerance + 1e-6 * scale))
      return true;
  }
  return false;
}

}  // namespace largesteps::bullet::detail
