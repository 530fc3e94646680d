#pragma once
// Exact continuous collision tests over a step (Provot 1997, Bridson et al. 2002): every
// particle moves on a straight line from its start to its end position, and a crossing can
// only happen when the four particles of a vertex-triangle or edge-edge pair become coplanar.
// Coplanarity is a cubic in the step fraction t; each of its roots in [0, 1] is checked for
// whether the point lies in the triangle (or the edges meet) at that instant, within a
// tolerance `tolerance` (m) that makes near misses count as crossings (conservative). A pair
// that grazes the other's plane without crossing it (a near-double root) is checked at the
// cubic's critical point as well. When the cubic vanishes to round-off (the four particles stay
// coplanar, as a flat sheet does) its roots mean nothing; the earliest t within the tolerance is
// then found from the pair's distance, which changes no faster than the particles' largest
// relative speed (near misses within about twice the tolerance count there).

#include <array>

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

// The four particles' start and end positions.
struct LinearMotion {
  std::array<Vector3, 4> start;
  std::array<Vector3, 4> end;
};

// The earliest step fraction t in [0, 1] at which the point (particle 0) touches the triangle
// (particles 1, 2, 3), or a negative value when it never does.
double vertexTriangleCrossing(const LinearMotion& motion, double tolerance);

// The earliest t in [0, 1] at which the edge (0, 1) touches the edge (2, 3), or a negative value.
double edgeEdgeCrossing(const LinearMotion& motion, double tolerance);

// The real roots in [0, 1] of a t^3 + b t^2 + c t + d (any of a, b, c may be zero), ascending;
// returns how many were written to `roots`. Found by bracketing between the critical points
// (where the cubic is monotone) and safeguarded Newton steps; a value within round-off of zero at
// a critical point or at an end counts as a root, so a double root is returned once and near-
// double roots are not both lost. The zero polynomial (every t a root) returns 0.
int cubicRootsInUnitInterval(double a, double b, double c, double d, std::array<double, 3>& roots);

}  // namespace largesteps::cloth
