#include "face_points.h"

#include <algorithm>
#include <cmath>

namespace largesteps::bullet::detail {

void facePoints(const ShapePart& part, const Pose& pose, double longestEdge, double thickness,
                std::vector<FacePoint>& points) {
  const bool smallRadius = part.radius * 8.0 * thickness < longestEdge * longestEdge;
  switch (part.kind) {
    case ShapeKind::box: {
      const Vector3 centre = pose.toWorld(Vector3::Zero());
      for (int corner = 0; corner < 8; ++corner) {
        const Vector3 local((corner & 1) ? part.halfExtents.x() : -part.halfExtents.x(),
                            (corner & 2) ? part.halfExtents.y() : -part.halfExtents.y(),
                            (corner & 4) ? part.halfExtents.z() : -part.halfExtents.z());
        points.push_back({pose.toWorld(local), centre, 0.0});
      }
      return;
    }
    case ShapeKind::sphere:
      if (smallRadius) {
        const Vector3 centre = pose.toWorld(Vector3::Zero());
        points.push_back({centre, centre, part.radius});
      }
      return;
    case ShapeKind::capsule:
      if (smallRadius) {
        Vector3 axis = Vector3::Zero();
        axis[part.upAxis] = part.halfHeight;
        for (const double side : {-1.0, 1.0}) {
          const Vector3 end = pose.toWorld(side * axis);
          points.push_back({end, end, part.radius});
        }
      }
      return;
    default:
      return;
  }
}

bool faceContact(const FacePoint& point, const Vector3& a, const Vector3& b, const Vector3& c,
                 double margin, FaceContact& contact) {
  const Vector3 u = b - a, v = c - a, w = point.point - a;
  Vector3 normal = u.cross(v);
  const double twiceArea = normal.norm();
  if (!(twiceArea > 0.0))
    return false;
  normal /= twiceArea;
  // Barycentric coordinates of the point's projection onto the triangle's plane.
  const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), uw = u.dot(w), vw = v.dot(w);
  const double determinant = uu * vv - uv * uv;
  const double beta = (vv * uw - uv * vw) / determinant;
  const double gamma = (uu * vw - uv * uw) / determinant;
  const double alpha = 1.0 - beta - gamma;
  if (!(alpha > margin && beta > margin && gamma > margin))
    return false;
  const Vector3 nearest = alpha * a + beta * b + gamma * c;
  // The cloth's side is away from the body's centre.
  if (normal.dot(nearest - point.centre) < 0.0)
    normal = -normal;
  contact.weights = {alpha, beta, gamma};
  contact.normal = normal;
  contact.gap = normal.dot(nearest - point.point) - point.radius;
  return true;
}

}  // namespace largesteps::bullet::detail
