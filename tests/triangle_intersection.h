#pragma once
// An exact triangle-triangle intersection test for the scene tests ("no triangle may pass
// through another", method.md section 7), written independently of the solver's proximity,
// continuous and self-contact code so that it can judge them.
//
// The rule: two triangles intersect when they share at least one point, so exactly touching
// triangles (a corner on the other's face, two edges meeting) do intersect, and so do coplanar
// triangles that overlap or touch; coplanar triangles that are apart do not. Signs come from
// orientation determinants in double precision; a determinant within its round-off bound
// (32 ulps of the sum of the magnitudes of its terms) counts as zero, that is as touching, so a
// configuration within round-off of touching is reported as intersecting. A zero-area triangle
// is met through its edges only, so two zero-area triangles are never reported (cloth meshes have
// none).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/types.h"

namespace largesteps::testing {

namespace triangle_intersection_detail {

using cloth::Vector2;
using cloth::Vector3;

constexpr double kZeroBound = 32.0 * std::numeric_limits<double>::epsilon();

// The sign of (b - a) x (c - a) . (d - a): positive when d is on the side a, b, c turn
// counter-clockwise around.
inline int orientation3(const Vector3& a, const Vector3& b, const Vector3& c, const Vector3& d) {
  const Vector3 u = b - a, v = c - a, w = d - a;
  const double determinant = u.cross(v).dot(w);
  const double magnitude = (std::abs(u.y() * v.z()) + std::abs(u.z() * v.y())) * std::abs(w.x()) +
                           (std::abs(u.z() * v.x()) + std::abs(u.x() * v.z())) * std::abs(w.y()) +
                           (std::abs(u.x() * v.y()) + std::abs(u.y() * v.x())) * std::abs(w.z());
  if (std::abs(determinant) <= kZeroBound * magnitude)
    return 0;
  return determinant > 0.0 ? 1 : -1;
}

// The sign of (b - a) x (c - a) in the plane.
inline int orientation2(const Vector2& a, const Vector2& b, const Vector2& c) {
  const Vector2 u = b - a, v = c - a;
  const double determinant = u.x() * v.y() - u.y() * v.x();
  const double magnitude = std::abs(u.x() * v.y()) + std::abs(u.y() * v.x());
  if (std::abs(determinant) <= kZeroBound * magnitude)
    return 0;
  return determinant > 0.0 ? 1 : -1;
}

// Whether c, collinear with a and b, lies within their box (so on the closed segment).
inline bool withinSegmentBox(const Vector2& a, const Vector2& b, const Vector2& c) {
  return c.x() >= std::min(a.x(), b.x()) && c.x() <= std::max(a.x(), b.x()) &&
         c.y() >= std::min(a.y(), b.y()) && c.y() <= std::max(a.y(), b.y());
}

// Closed segments pq and ab in the plane.
inline bool segmentsMeet2(const Vector2& p, const Vector2& q, const Vector2& a, const Vector2& b) {
  const int o1 = orientation2(p, q, a), o2 = orientation2(p, q, b);
  const int o3 = orientation2(a, b, p), o4 = orientation2(a, b, q);
  if (o1 * o2 < 0 && o3 * o4 < 0)
    return true;
  return (o1 == 0 && withinSegmentBox(p, q, a)) || (o2 == 0 && withinSegmentBox(p, q, b)) ||
         (o3 == 0 && withinSegmentBox(a, b, p)) || (o4 == 0 && withinSegmentBox(a, b, q));
}

// Point p in the closed triangle abc in the plane; a zero-area triangle contains nothing here
// (its edges are tested as segments by the callers).
inline bool pointInTriangle2(const Vector2& p, const std::array<Vector2, 3>& t) {
  if (orientation2(t[0], t[1], t[2]) == 0)
    return false;
  const int o0 = orientation2(t[0], t[1], p), o1 = orientation2(t[1], t[2], p),
            o2 = orientation2(t[2], t[0], p);
  const bool anyPositive = o0 > 0 || o1 > 0 || o2 > 0;
  const bool anyNegative = o0 < 0 || o1 < 0 || o2 < 0;
  return !(anyPositive && anyNegative);
}

// The two coordinates left when the normal's dominant axis is dropped: a projection that keeps
// every in-plane orientation (up to one common sign) for points of that plane.
inline Vector2 project(const Vector3& point, int droppedAxis) {
  if (droppedAxis == 0)
    return Vector2(point.y(), point.z());
  if (droppedAxis == 1)
    return Vector2(point.z(), point.x());
  return Vector2(point.x(), point.y());
}

inline int dominantAxis(const Vector3& normal) {
  const Vector3 magnitude = normal.cwiseAbs();
  if (magnitude.x() >= magnitude.y() && magnitude.x() >= magnitude.z())
    return 0;
  return magnitude.y() >= magnitude.z() ? 1 : 2;
}

// Closed segment against closed triangle, all in one plane (the triangle's normal given). A
// zero-area triangle meets nothing here: it is a segment, whose meetings the caller finds
// through its own edges against the other triangle.
inline bool segmentMeetsTriangleInPlane(const Vector3& p, const Vector3& q,
                                        const std::array<Vector3, 3>& t, const Vector3& normal) {
  const int axis = dominantAxis(normal);
  const Vector2 p2 = project(p, axis), q2 = project(q, axis);
  const std::array<Vector2, 3> t2 = {project(t[0], axis), project(t[1], axis), project(t[2], axis)};
  if (orientation2(t2[0], t2[1], t2[2]) == 0)
    return false;
  for (int k = 0; k < 3; ++k) {
    if (segmentsMeet2(p2, q2, t2[static_cast<std::size_t>(k)],
                      t2[static_cast<std::size_t>((k + 1) % 3)]))
      return true;
  }
  return pointInTriangle2(p2, t2) || pointInTriangle2(q2, t2);
}

// Closed segment pq against closed triangle t in space.
inline bool segmentMeetsTriangle(const Vector3& p, const Vector3& q,
                                 const std::array<Vector3, 3>& t) {
  const int sideP = orientation3(t[0], t[1], t[2], p);
  const int sideQ = orientation3(t[0], t[1], t[2], q);
  if (sideP * sideQ > 0)
    return false;  // both strictly on one side
  if (sideP == 0 && sideQ == 0) {
    return segmentMeetsTriangleInPlane(p, q, t, (t[1] - t[0]).cross(t[2] - t[0]));
  }
  // The line through p and q passes through the closed triangle when it passes no two of its
  // edges on opposite sides.
  const int o0 = orientation3(p, q, t[0], t[1]), o1 = orientation3(p, q, t[1], t[2]),
            o2 = orientation3(p, q, t[2], t[0]);
  const bool anyPositive = o0 > 0 || o1 > 0 || o2 > 0;
  const bool anyNegative = o0 < 0 || o1 < 0 || o2 < 0;
  return !(anyPositive && anyNegative);
}

}  // namespace triangle_intersection_detail

// Whether the closed triangles (a0, a1, a2) and (b0, b1, b2) share a point (see the rule above).
// Two triangles meet exactly when an edge of one meets the other (their intersection's ends lie
// on edges), or, coplanar, when one lies inside the other.
inline bool trianglesIntersect(const cloth::Vector3& a0, const cloth::Vector3& a1,
                               const cloth::Vector3& a2, const cloth::Vector3& b0,
                               const cloth::Vector3& b1, const cloth::Vector3& b2) {
  namespace detail = triangle_intersection_detail;
  const std::array<cloth::Vector3, 3> a = {a0, a1, a2}, b = {b0, b1, b2};
  // Cheap exact rejection: one triangle strictly on one side of the other's plane.
  const int s0 = detail::orientation3(a0, a1, a2, b0), s1 = detail::orientation3(a0, a1, a2, b1),
            s2 = detail::orientation3(a0, a1, a2, b2);
  if ((s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0))
    return false;
  for (int k = 0; k < 3; ++k) {
    const auto from = static_cast<std::size_t>(k), to = static_cast<std::size_t>((k + 1) % 3);
    if (detail::segmentMeetsTriangle(a[from], a[to], b))
      return true;
    if (detail::segmentMeetsTriangle(b[from], b[to], a))
      return true;
  }
  // Coplanar with no edges meeting: one may still lie inside the other.
  if (s0 == 0 && s1 == 0 && s2 == 0) {
    cloth::Vector3 normal = (a1 - a0).cross(a2 - a0);
    if (normal.squaredNorm() == 0.0)
      normal = (b1 - b0).cross(b2 - b0);
    const int axis = detail::dominantAxis(normal);
    const std::array<cloth::Vector2, 3> a2d = {detail::project(a0, axis), detail::project(a1, axis),
                                               detail::project(a2, axis)};
    const std::array<cloth::Vector2, 3> b2d = {detail::project(b0, axis), detail::project(b1, axis),
                                               detail::project(b2, axis)};
    return detail::pointInTriangle2(a2d[0], b2d) || detail::pointInTriangle2(b2d[0], a2d);
  }
  return false;
}

// The number of pairs of the asset's triangles that share no particle and intersect at
// `positions` (3 entries per particle, m). Broad phase: a uniform grid with cells the size of
// the mean triangle box; a pair is tested only in the cell holding the lower corner of the
// intersection of the two boxes, so once.
inline int countIntersectingTrianglePairs(const cloth::ClothAsset& asset,
                                          const cloth::Vector& positions) {
  namespace detail = triangle_intersection_detail;
  using cloth::Vector3;
  const auto& triangles = asset.triangles();
  const std::size_t count = triangles.size();
  std::vector<Vector3> lower(count), upper(count);
  std::vector<std::array<Vector3, 3>> corners(count);
  double meanSize = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    for (std::size_t k = 0; k < 3; ++k)
      corners[i][k] = cloth::particle(positions, triangles[i].particles[k]);
    lower[i] = corners[i][0].cwiseMin(corners[i][1]).cwiseMin(corners[i][2]);
    upper[i] = corners[i][0].cwiseMax(corners[i][1]).cwiseMax(corners[i][2]);
    meanSize += (upper[i] - lower[i]).maxCoeff();
  }
  if (count == 0)
    return 0;
  meanSize /= static_cast<double>(count);
  const double cellSize = meanSize > 0.0 ? meanSize : 1.0;
  const auto cellOf = [cellSize](double coordinate) {
    return static_cast<std::int64_t>(std::floor(coordinate / cellSize));
  };
  // 21 bits a coordinate: unique for grids up to about two million cells along each axis.
  const auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    const std::int64_t mask = (std::int64_t{1} << 21) - 1;
    return static_cast<std::uint64_t>(((x & mask) << 42) | ((y & mask) << 21) | (z & mask));
  };
  struct Entry {
    std::uint64_t cell;
    std::size_t triangle;
    bool operator<(const Entry& other) const {
      return cell != other.cell ? cell < other.cell : triangle < other.triangle;
    }
  };
  std::vector<Entry> entries;
  entries.reserve(count * 4);
  for (std::size_t i = 0; i < count; ++i) {
    for (std::int64_t x = cellOf(lower[i].x()); x <= cellOf(upper[i].x()); ++x)
      for (std::int64_t y = cellOf(lower[i].y()); y <= cellOf(upper[i].y()); ++y)
        for (std::int64_t z = cellOf(lower[i].z()); z <= cellOf(upper[i].z()); ++z)
          entries.push_back({key(x, y, z), i});
  }
  std::sort(entries.begin(), entries.end());

  int intersecting = 0;
  for (std::size_t begin = 0; begin < entries.size();) {
    std::size_t finish = begin;
    while (finish < entries.size() && entries[finish].cell == entries[begin].cell)
      ++finish;
    for (std::size_t m = begin; m < finish; ++m) {
      for (std::size_t n = m + 1; n < finish; ++n) {
        const std::size_t i = entries[m].triangle, j = entries[n].triangle;
        if ((lower[i].array() > upper[j].array()).any() ||
            (lower[j].array() > upper[i].array()).any())
          continue;
        const Vector3 corner = lower[i].cwiseMax(lower[j]);
        if (key(cellOf(corner.x()), cellOf(corner.y()), cellOf(corner.z())) != entries[begin].cell)
          continue;
        bool shared = false;
        for (cloth::Index p : triangles[i].particles)
          for (cloth::Index q : triangles[j].particles)
            shared = shared || p == q;
        if (shared)
          continue;
        if (trianglesIntersect(corners[i][0], corners[i][1], corners[i][2], corners[j][0],
                               corners[j][1], corners[j][2]))
          ++intersecting;
      }
    }
    begin = finish;
  }
  return intersecting;
}

}  // namespace largesteps::testing
