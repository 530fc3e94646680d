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
        FacePoint point;
        point.point = pose.toWorld(local);
        point.centre = centre;
        point.corner = true;
        for (int axis = 0; axis < 3; ++axis) {
          Vector3 outward = Vector3::Zero();
          outward[axis] = local[axis] > 0.0 ? 1.0 : -1.0;
          point.faceNormals[static_cast<std::size_t>(axis)] = pose.rotation * outward;
        }
        points.push_back(point);
      }
      return;
    }
    case ShapeKind::sphere:
      if (smallRadius) {
        const Vector3 centre = pose.toWorld(Vector3::Zero());
        FacePoint point;
        point.point = point.centre = centre;
        point.radius = part.radius;
        points.push_back(point);
      }
      return;
    case ShapeKind::capsule:
      if (smallRadius) {
        Vector3 axis = Vector3::Zero();
        axis[part.upAxis] = part.halfHeight;
        for (const double side : {-1.0, 1.0}) {
          const Vector3 end = pose.toWorld(side * axis);
          FacePoint point;
          point.point = point.centre = end;
          point.radius = part.radius;
          points.push_back(point);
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
  // A box's corner meets a triangle facing it, not one facing against one of its faces by more
  // than 60 degrees: there the face (or the body beyond) is what the triangle lies against, and
  // the particle and edge contacts hold it. A triangle hanging beside a table's leg, nearly
  // parallel to the line from the leg's top corner to its centre, got a gap of -1.6 cm from that
  // corner, and a spring that tore the tablecloth; so did one on the table's top from its bottom
  // corners. Under a hammock's box, triangles tilted up to 60 degrees against a bottom corner's
  // side faces are held by it.
  if (point.corner && std::any_of(point.faceNormals.begin(), point.faceNormals.end(),
                                  [&](const Vector3& face) { return normal.dot(face) < -0.5; }))
    return false;
  contact.weights = {alpha, beta, gamma};
  contact.normal = normal;
  contact.gap = normal.dot(nearest - point.point) - point.radius;
  return true;
}

}  // namespace largesteps::bullet::detail
