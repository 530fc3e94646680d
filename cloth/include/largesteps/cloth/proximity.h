#pragma once
// Closest points between a point and a triangle and between two segments: the proximity tests
// of cloth-cloth contact (and of obstacle features against cloth edges). Exact in real
// arithmetic, robust to degenerate (needle or zero-area) triangles and parallel segments: the
// interior solution of the normal equations is used only when they are well conditioned, and
// the boundary candidates (point-segment projections) otherwise. When several points are
// equally close (parallel segments) one of them is returned.

#include <array>

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

struct PointTriangleProximity {
  double distance = 0.0;                // m
  Vector3 closest = Vector3::Zero();    // on the triangle
  std::array<double, 3> barycentric{};  // of `closest`, each in [0, 1], summing to 1
};
PointTriangleProximity pointTriangleProximity(const Vector3& point, const Vector3& a,
                                              const Vector3& b, const Vector3& c);

struct SegmentSegmentProximity {
  double distance = 0.0;    // m
  double s = 0.0, t = 0.0;  // closest points p0 + s (p1 - p0) and q0 + t (q1 - q0)
  Vector3 onFirst = Vector3::Zero();
  Vector3 onSecond = Vector3::Zero();
};
SegmentSegmentProximity segmentSegmentProximity(const Vector3& p0, const Vector3& p1,
                                                const Vector3& q0, const Vector3& q1);

}  // namespace largesteps::cloth
