#pragma once
// What the end-of-step tests cannot see: a cloth edge that passes over a rod, a wire or a
// plate's rim within one step, both its particles going by on either side. The edge is tested
// relative to the body: its start positions are carried into the body's end pose (start ->
// body frame at the start -> world at the end), so a moving body sweeps the cloth the way the
// cloth sweeps it, and the feature is fixed while the edge moves linearly.
// Private to largesteps_cloth_bullet.

#include <utility>
#include <vector>

#include "shape_distance.h"

namespace largesteps::bullet::detail {

// A start position seen from the body's end pose (m).
inline Vector3 carriedToEnd(const Pose& start, const Pose& end, const Vector3& point) {
  return end.toWorld(start.toLocal(point));
}

// The thin features of a part a cloth edge can pass over without either particle touching
// it, as world segments at `pose`: the axis of a capsule or a cylinder, the twelve edges of a
// box. None for spheres, planes, meshes and other convex shapes.
void featureSegments(const ShapePart& part, const Pose& pose,
                     std::vector<std::pair<Vector3, Vector3>>& segments);

// The radius about the body's origin within which the part lies (m): how far a point of it
// moves at most under a rotation of one radian. 0 for a plane (a plane's sweep is not tested).
double reachRadius(const ShapePart& part);

// Whether the edge moving linearly from (a0, b0) to (a1, b1) meets the fixed segment p q at
// some time of the step. The edge's line and the segment's are coplanar where
// ((b - a) x (q - p)) . (a - p) = 0, a quadratic in time (the segment does not move); at each
// root in [0, 1] the two segments are tested for a common point.
bool edgeMeetsSegment(const Vector3& a0, const Vector3& b0, const Vector3& a1, const Vector3& b1,
                      const Vector3& p, const Vector3& q);

}  // namespace largesteps::bullet::detail
