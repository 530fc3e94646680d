#include "largesteps/cloth/proximity.h"

#include <algorithm>
#include <cmath>

namespace largesteps::cloth {
namespace {

// Below this squared sine of the angle between two directions (the triangle's two edges, or the
// two segments) the interior solution of the 2x2 normal equations is not used at all: its
// determinant is then mostly round-off. The boundary candidates give the exact answer for every
// degenerate or parallel configuration.
constexpr double kDegenerateSineSquared = 1e-12;
// Above this squared sine the interior solution is accurate to a few ulps and, when it lies
// inside, is the answer; between the two it is only one candidate among the boundary ones.
constexpr double kWellConditionedSineSquared = 1e-6;

// The parameter in [0, 1] of the point of the segment a + u (b - a) closest to `point`; a
// zero-length segment gives 0.
double closestParameterOnSegment(const Vector3& point, const Vector3& a, const Vector3& b) {
  const Vector3 direction = b - a;
  const double lengthSquared = direction.squaredNorm();
  if (lengthSquared <= 0.0)
    return 0.0;
  return std::clamp((point - a).dot(direction) / lengthSquared, 0.0, 1.0);
}

}  // namespace

// The closest point is either the projection into the triangle's interior (when that projection
// has no negative barycentric coordinate) or lies on one of the three edges. Computing the edge
// candidates as point-segment problems keeps zero-area and needle triangles exact: their
// closest point is always on the boundary, where no division by the area happens.
PointTriangleProximity pointTriangleProximity(const Vector3& point, const Vector3& a,
                                              const Vector3& b, const Vector3& c) {
  PointTriangleProximity result;
  double bestSquared = -1.0;
  const Vector3 edge1 = b - a;
  const Vector3 edge2 = c - a;
  const Vector3 offset = point - a;
  const double d11 = edge1.squaredNorm();
  const double d12 = edge1.dot(edge2);
  const double d22 = edge2.squaredNorm();
  const double determinant = d11 * d22 - d12 * d12;  // |edge1 x edge2|^2 (Lagrange identity)
  if (determinant > kDegenerateSineSquared * d11 * d22) {
    const double r1 = offset.dot(edge1);
    const double r2 = offset.dot(edge2);
    const double weightB = (d22 * r1 - d12 * r2) / determinant;
    const double weightC = (d11 * r2 - d12 * r1) / determinant;
    const double weightA = 1.0 - weightB - weightC;
    if (weightA >= 0.0 && weightB >= 0.0 && weightC >= 0.0) {
      result.barycentric = {weightA, weightB, weightC};
      result.closest = weightA * a + weightB * b + weightC * c;
      bestSquared = (point - result.closest).squaredNorm();
      if (determinant > kWellConditionedSineSquared * d11 * d22) {
        result.distance = std::sqrt(bestSquared);
        return result;
      }
    }
  }
  // On the boundary: the best of the three edges (a, b), (b, c), (c, a).
  const Vector3* corners[3] = {&a, &b, &c};
  for (int edge = 0; edge < 3; ++edge) {
    const int from = edge, to = (edge + 1) % 3;
    const double u = closestParameterOnSegment(point, *corners[from], *corners[to]);
    const Vector3 onEdge = (1.0 - u) * *corners[from] + u * *corners[to];
    const double squared = (point - onEdge).squaredNorm();
    if (bestSquared < 0.0 || squared < bestSquared) {
      bestSquared = squared;
      result.barycentric = {0.0, 0.0, 0.0};
      result.barycentric[static_cast<std::size_t>(from)] = 1.0 - u;
      result.barycentric[static_cast<std::size_t>(to)] = u;
      result.closest = onEdge;
    }
  }
  result.distance = std::sqrt(bestSquared);
  return result;
}

// The squared distance between p0 + s d1 and q0 + t d2 is a convex quadratic over the unit
// square of (s, t). Its minimum is the unconstrained one when that lies inside the square and
// the directions are not (nearly) parallel; otherwise it lies on an edge of the square, where
// one parameter is 0 or 1 and the other is a point-segment projection. Taking the smallest of
// all candidates is exact for parallel, collinear and zero-length segments alike.
SegmentSegmentProximity segmentSegmentProximity(const Vector3& p0, const Vector3& p1,
                                                const Vector3& q0, const Vector3& q1) {
  SegmentSegmentProximity result;
  double bestSquared = -1.0;
  auto consider = [&](double s, double t) {
    const Vector3 onFirst = (1.0 - s) * p0 + s * p1;
    const Vector3 onSecond = (1.0 - t) * q0 + t * q1;
    const double squared = (onFirst - onSecond).squaredNorm();
    if (bestSquared < 0.0 || squared < bestSquared) {
      bestSquared = squared;
      result.s = s;
      result.t = t;
      result.onFirst = onFirst;
      result.onSecond = onSecond;
    }
  };

  const Vector3 first = p1 - p0;
  const Vector3 second = q1 - q0;
  const Vector3 offset = p0 - q0;
  const double a = first.squaredNorm();
  const double b = first.dot(second);
  const double e = second.squaredNorm();
  const double determinant = a * e - b * b;  // |first x second|^2
  if (determinant > kDegenerateSineSquared * a * e) {
    const double c = first.dot(offset);
    const double f = second.dot(offset);
    const double s = (b * f - c * e) / determinant;
    const double t = (a * f - b * c) / determinant;
    if (s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= 1.0) {
      consider(s, t);
      if (determinant > kWellConditionedSineSquared * a * e) {
        result.distance = std::sqrt(bestSquared);
        return result;
      }
    }
  }
  consider(0.0, closestParameterOnSegment(p0, q0, q1));
  consider(1.0, closestParameterOnSegment(p1, q0, q1));
  consider(closestParameterOnSegment(q0, p0, p1), 0.0);
  consider(closestParameterOnSegment(q1, p0, p1), 1.0);
  result.distance = std::sqrt(bestSquared);
  return result;
}

}  // namespace largesteps::cloth
