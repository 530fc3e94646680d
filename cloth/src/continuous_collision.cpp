#include "largesteps/cloth/continuous_collision.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "largesteps/cloth/proximity.h"

namespace largesteps::cloth {
namespace {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
// A cubic's value counts as zero when it is within this many ulps of the sum of the magnitudes
// of its terms: Horner's rule with three multiply-adds is accurate to about 6 ulps of that sum,
// so a smaller value has no reliable sign (a double root computed from rounded coefficients).
constexpr double kZeroValueUlps = 8.0;
// A motion whose coplanarity cubic has every coefficient below this fraction of L^3 (L the
// largest relative coordinate of the four particles, m) is treated as coplanar throughout: the
// coefficients are then not much above their own round-off (about 1e-14 L^3), so the signs of
// the cubic, and with them its roots, mean nothing.
constexpr double kCoplanarFraction = 1e-12;
// Cost cap of the distance-bound search used for coplanar motions (distance evaluations). When
// it runs out the pair is reported as touching: conservative, and it can only happen when the
// pair stays within a small fraction of its relative speed of the tolerance for a long stretch.
constexpr int kCoplanarEvaluationBudget = 256;

struct Cubic {
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;  // a t^3 + b t^2 + c t + d

  double value(double t) const { return ((a * t + b) * t + c) * t + d; }
  double slope(double t) const { return (3.0 * a * t + 2.0 * b) * t + c; }
  // The value, or exactly 0 when it is within round-off of zero.
  double valueOrZero(double t) const {
    const double v = value(t);
    const double magnitude = ((std::abs(a) * t + std::abs(b)) * t + std::abs(c)) * t + std::abs(d);
    return std::abs(v) <= kZeroValueUlps * kEpsilon * magnitude ? 0.0 : v;
  }
};

// The roots in the open interval (0, 1) of A t^2 + B t + C, ascending (the cubic's critical
// points). The form q = -(B + sign(B) sqrt(disc)) / 2 with roots q / A and C / q avoids the
// cancellation of the textbook formula; a vanishing A leaves the linear root.
int quadraticRootsInOpenUnitInterval(double quadratic, double linear, double constant,
                                     std::array<double, 2>& roots) {
  std::array<double, 2> candidates{};
  int found = 0;
  if (quadratic == 0.0) {
    if (linear != 0.0)
      candidates[found++] = -constant / linear;
  } else {
    const double discriminant = linear * linear - 4.0 * quadratic * constant;
    if (discriminant >= 0.0) {
      const double q = -0.5 * (linear + std::copysign(std::sqrt(discriminant), linear));
      if (q == 0.0) {  // linear == 0 and discriminant == 0: constant == 0, a double root at 0
        candidates[found++] = 0.0;
      } else {
        candidates[found++] = q / quadratic;
        candidates[found++] = constant / q;
      }
    }
  }
  int count = 0;
  for (int i = 0; i < found; ++i) {
    const double t = candidates[static_cast<std::size_t>(i)];
    if (t > 0.0 && t < 1.0)
      roots[static_cast<std::size_t>(count++)] = t;
  }
  if (count == 2) {
    if (roots[0] > roots[1])
      std::swap(roots[0], roots[1]);
    if (roots[0] == roots[1])
      count = 1;
  }
  return count;
}

// The root of a cubic that is monotone on [low, high] with values of opposite (non-zero) signs
// at the ends: Newton's method kept inside the shrinking bracket, bisecting whenever a Newton
// step would leave it, so convergence is guaranteed and usually quadratic.
double refineBracketedRoot(const Cubic& cubic, double low, double high, double valueAtLow) {
  double t = 0.5 * (low + high);
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double v = cubic.valueOrZero(t);
    if (v == 0.0)
      return t;
    if ((v < 0.0) == (valueAtLow < 0.0)) {
      low = t;
    } else {
      high = t;
    }
    if (high - low <= 2.0 * kEpsilon)
      return 0.5 * (low + high);
    const double slope = cubic.slope(t);
    double next = slope != 0.0 ? t - v / slope : low;
    if (!(next > low && next < high))
      next = 0.5 * (low + high);
    if (std::abs(next - t) <= kEpsilon * 0.5)
      return next;
    t = next;
  }
  return t;
}

// The triple product p(t) . (u(t) x w(t)) of three vectors moving linearly, p(t) = p + t dp and
// so on, as a cubic in t: zero exactly when the three are coplanar.
Cubic tripleProductCubic(const Vector3& p, const Vector3& dp, const Vector3& u, const Vector3& du,
                         const Vector3& w, const Vector3& dw) {
  const Vector3 constantCross = u.cross(w);
  const Vector3 linearCross = u.cross(dw) + du.cross(w);
  const Vector3 quadraticCross = du.cross(dw);
  Cubic cubic;
  cubic.d = p.dot(constantCross);
  cubic.c = p.dot(linearCross) + dp.dot(constantCross);
  cubic.b = p.dot(quadraticCross) + dp.dot(linearCross);
  cubic.a = dp.dot(quadraticCross);
  return cubic;
}

// The four particles at step fraction t, on their straight lines.
std::array<Vector3, 4> positionsAt(const LinearMotion& motion, double t) {
  std::array<Vector3, 4> x;
  for (std::size_t k = 0; k < 4; ++k)
    x[k] = motion.start[k] + t * (motion.end[k] - motion.start[k]);
  return x;
}

// The distance of the pair at t, for either kind.
double pairDistance(const LinearMotion& motion, double t, bool edgeEdge) {
  const std::array<Vector3, 4> x = positionsAt(motion, t);
  if (edgeEdge)
    return segmentSegmentProximity(x[0], x[1], x[2], x[3]).distance;
  return pointTriangleProximity(x[0], x[1], x[2], x[3]).distance;
}

// The earliest t at which a pair that stays (nearly) coplanar comes within `tolerance`, where the
// cubic cannot tell. The pair's distance changes at most as fast as the largest relative speed
// of a particle of one element against one of the other, `speed` (m per unit of t), so on
// [low, high] it is at least (d(low) + d(high) - speed (high - low)) / 2: an interval whose bound
// is above the tolerance is cleared, any other is halved (earliest half first).
class CoplanarSearch {
 public:
  CoplanarSearch(const LinearMotion& motion, double tolerance, bool edgeEdge, double speed)
      : motion_(motion), tolerance_(tolerance), edgeEdge_(edgeEdge), speed_(speed) {}

  double earliest() {
    const double atStart = pairDistance(motion_, 0.0, edgeEdge_);
    if (atStart <= tolerance_)
      return 0.0;
    if (speed_ == 0.0)
      return -1.0;  // moving rigidly: the distance stays what it is
    return search(0.0, 1.0, atStart, pairDistance(motion_, 1.0, edgeEdge_));
  }

 private:
  double search(double low, double high, double atLow, double atHigh) {
    if (0.5 * (atLow + atHigh - speed_ * (high - low)) > tolerance_)
      return -1.0;
    // Once the pair moves less than the tolerance over the interval, halving it further cannot
    // move the answer by more than that: report the touch at its start (so near misses within
    // about twice the tolerance count here). The budget stops pathological cases the same way.
    if (speed_ * (high - low) <= tolerance_)
      return low;
    if (++evaluations_ > kCoplanarEvaluationBudget)
      return low;
    const double middle = 0.5 * (low + high);
    const double atMiddle = pairDistance(motion_, middle, edgeEdge_);
    const double early = search(low, middle, atLow, atMiddle);
    if (early >= 0.0)
      return early;
    if (atMiddle <= tolerance_)
      return middle;
    return search(middle, high, atMiddle, atHigh);
  }

  const LinearMotion& motion_;
  double tolerance_;
  bool edgeEdge_;
  double speed_;
  int evaluations_ = 0;
};

// The shared part of both tests. `p`, `u`, `w` are the three difference vectors whose triple
// product vanishes at coplanarity; `firstElement` says which particles belong to the first
// element (the vertex, or edge 0), for the relative speed of the coplanar search.
double earliestCrossing(const LinearMotion& motion, double tolerance, bool edgeEdge,
                        const Vector3& p, const Vector3& dp, const Vector3& u, const Vector3& du,
                        const Vector3& w, const Vector3& dw, int firstElement) {
  // The largest relative move of a particle of one element against one of the other over the
  // step, m. Every point of one element moves against every point of the other by at most this
  // (they are convex combinations), so the pair's distance falls by at most `speed` t by t.
  double speed = 0.0;
  for (int i = 0; i < firstElement; ++i) {
    for (int j = firstElement; j < 4; ++j) {
      const auto si = static_cast<std::size_t>(i), sj = static_cast<std::size_t>(j);
      speed = std::max(
          speed, ((motion.end[si] - motion.start[si]) - (motion.end[sj] - motion.start[sj])).norm());
    }
  }
  // A pair that starts farther apart than its relative move plus the tolerance cannot touch:
  // one distance instead of the cubic's roots and a distance at each. Most candidates of a cloth
  // (neighbours a cell apart, moving together) end here. The slack (m) is far above the
  // distance's round-off.
  constexpr double kSlack = 1e-12;
  if (pairDistance(motion, 0.0, edgeEdge) > tolerance + speed + kSlack)
    return -1.0;

  const Cubic cubic = tripleProductCubic(p, dp, u, du, w, dw);
  const double scale = std::max({p.cwiseAbs().maxCoeff(), u.cwiseAbs().maxCoeff(),
                                 w.cwiseAbs().maxCoeff(), (p + dp).cwiseAbs().maxCoeff(),
                                 (u + du).cwiseAbs().maxCoeff(), (w + dw).cwiseAbs().maxCoeff()});
  const double largest =
      std::max({std::abs(cubic.a), std::abs(cubic.b), std::abs(cubic.c), std::abs(cubic.d)});
  if (largest <= kCoplanarFraction * scale * scale * scale)
    return CoplanarSearch(motion, tolerance, edgeEdge, speed).earliest();

  // Coplanar instants, then the cubic's critical points where the pair is within the tolerance
  // of coplanar (a near-double root: the element grazes the other's plane or line and turns
  // back, with no sign change to bracket). The earliest of them where the elements meet wins.
  double earliest = -1.0;
  std::array<double, 3> roots{};
  const int rootCount = cubicRootsInUnitInterval(cubic.a, cubic.b, cubic.c, cubic.d, roots);
  for (int i = 0; i < rootCount; ++i) {
    const double t = roots[static_cast<std::size_t>(i)];
    if (pairDistance(motion, t, edgeEdge) <= tolerance) {
      earliest = t;
      break;
    }
  }
  std::array<double, 2> critical{};
  const int criticalCount =
      quadraticRootsInOpenUnitInterval(3.0 * cubic.a, 2.0 * cubic.b, cubic.c, critical);
  for (int i = 0; i < criticalCount; ++i) {
    const double t = critical[static_cast<std::size_t>(i)];
    if (earliest >= 0.0 && t >= earliest)
      break;
    // |p . (u x w)| / |u x w| is the distance of the point from the plane (or between the two
    // lines), a lower bound of the pair's distance: cheap rejection.
    const double normalLength = (u + t * du).cross(w + t * dw).norm();
    if (std::abs(cubic.value(t)) > tolerance * normalLength)
      continue;
    if (pairDistance(motion, t, edgeEdge) <= tolerance) {
      earliest = t;
      break;
    }
  }
  return earliest;
}

}  // namespace

int cubicRootsInUnitInterval(double a, double b, double c, double d, std::array<double, 3>& roots) {
  if (a == 0.0 && b == 0.0 && c == 0.0 && d == 0.0)
    return 0;  // every t: no isolated root
  const Cubic cubic{a, b, c, d};
  // Between consecutive critical points the cubic is monotone, so each piece holds at most one
  // root, bracketed by a sign change of its end values; an end value within round-off of zero
  // is itself a root (this is how a double root at a critical point is found).
  std::array<double, 2> critical{};
  const int criticalCount = quadraticRootsInOpenUnitInterval(3.0 * a, 2.0 * b, c, critical);
  std::array<double, 4> points{};
  std::array<double, 4> values{};
  int pointCount = 0;
  points[static_cast<std::size_t>(pointCount++)] = 0.0;
  for (int i = 0; i < criticalCount; ++i)
    points[static_cast<std::size_t>(pointCount++)] = critical[static_cast<std::size_t>(i)];
  points[static_cast<std::size_t>(pointCount++)] = 1.0;
  for (int i = 0; i < pointCount; ++i)
    values[static_cast<std::size_t>(i)] = cubic.valueOrZero(points[static_cast<std::size_t>(i)]);

  int count = 0;
  auto add = [&](double t) {
    if (count < 3 && (count == 0 || t > roots[static_cast<std::size_t>(count - 1)]))
      roots[static_cast<std::size_t>(count++)] = t;
  };
  for (int i = 0; i < pointCount; ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (values[si] == 0.0)
      add(points[si]);
    if (i + 1 < pointCount && values[si] != 0.0 && values[si + 1] != 0.0 &&
        (values[si] < 0.0) != (values[si + 1] < 0.0))
      add(refineBracketedRoot(cubic, points[si], points[si + 1], values[si]));
  }
  return count;
}

// Vertex 0 against triangle (1, 2, 3): coplanar when (x0 - x1) . ((x2 - x1) x (x3 - x1)) = 0.
double vertexTriangleCrossing(const LinearMotion& motion, double tolerance) {
  const auto& s = motion.start;
  const auto& e = motion.end;
  const Vector3 p = s[0] - s[1], u = s[2] - s[1], w = s[3] - s[1];
  const Vector3 dp = (e[0] - e[1]) - p, du = (e[2] - e[1]) - u, dw = (e[3] - e[1]) - w;
  return earliestCrossing(motion, tolerance, false, p, dp, u, du, w, dw, 1);
}

// Edge (0, 1) against edge (2, 3): coplanar when (x2 - x0) . ((x1 - x0) x (x3 - x2)) = 0.
double edgeEdgeCrossing(const LinearMotion& motion, double tolerance) {
  const auto& s = motion.start;
  const auto& e = motion.end;
  const Vector3 p = s[2] - s[0], u = s[1] - s[0], w = s[3] - s[2];
  const Vector3 dp = (e[2] - e[0]) - p, du = (e[1] - e[0]) - u, dw = (e[3] - e[2]) - w;
  return earliestCrossing(motion, tolerance, true, p, dp, u, du, w, dw, 2);
}

}  // namespace largesteps::cloth
