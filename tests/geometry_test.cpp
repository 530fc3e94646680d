// The geometry under cloth-cloth contact: closest points (against dense brute-force sampling, on
// random and degenerate triangles and segments), the cubic root finder (against constructed
// roots), the continuous vertex-triangle and edge-edge tests (against constructed crossings and
// fine time sampling), and the tests' own triangle-triangle intersection test.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "largesteps/cloth/continuous_collision.h"
#include "largesteps/cloth/proximity.h"
#include "triangle_intersection.h"

using namespace largesteps::cloth;
using largesteps::testing::countIntersectingTrianglePairs;
using largesteps::testing::trianglesIntersect;

namespace {

class Random {
 public:
  explicit Random(unsigned seed) : engine_(seed) {}
  double uniform(double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(engine_);
  }
  Vector3 point(double extent) {
    return Vector3(uniform(-extent, extent), uniform(-extent, extent), uniform(-extent, extent));
  }
  int integer(int count) { return std::uniform_int_distribution<int>(0, count - 1)(engine_); }

 private:
  std::mt19937 engine_;
};

// A random triangle, of one of several shapes: generic, needle, collinear, two corners equal,
// all three equal.
std::array<Vector3, 3> randomTriangle(Random& random, int shape) {
  const Vector3 a = random.point(1.0), b = random.point(1.0);
  switch (shape) {
    case 1:
      return {a, b, a + 0.37 * (b - a) + 1e-9 * random.point(1.0)};  // needle
    case 2:
      return {a, b, a + 0.6 * (b - a)};  // collinear, zero area
    case 3:
      return {a, a, b};
    case 4:
      return {a, a, a};
    default:
      return {a, b, random.point(1.0)};
  }
}

// The smallest distance from `point` to a barycentric grid of the triangle with `steps`
// intervals per side: an upper bound of the exact distance, within diameter / steps of it.
double sampledPointTriangleDistance(const Vector3& point, const std::array<Vector3, 3>& t,
                                    int steps) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i) {
    for (int j = 0; i + j <= steps; ++j) {
      const double u = static_cast<double>(i) / steps, v = static_cast<double>(j) / steps;
      const Vector3 sample = (1.0 - u - v) * t[0] + u * t[1] + v * t[2];
      best = std::min(best, (point - sample).norm());
    }
  }
  return best;
}

double sampledSegmentDistance(const Vector3& p0, const Vector3& p1, const Vector3& q0,
                              const Vector3& q1, int steps) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i) {
    const Vector3 a = p0 + (static_cast<double>(i) / steps) * (p1 - p0);
    for (int j = 0; j <= steps; ++j) {
      const Vector3 b = q0 + (static_cast<double>(j) / steps) * (q1 - q0);
      best = std::min(best, (a - b).norm());
    }
  }
  return best;
}

double diameter(const std::array<Vector3, 3>& t) {
  return std::max({(t[0] - t[1]).norm(), (t[1] - t[2]).norm(), (t[2] - t[0]).norm()});
}

LinearMotion motionOf(const std::array<Vector3, 4>& start, const std::array<Vector3, 4>& end) {
  LinearMotion motion;
  motion.start = start;
  motion.end = end;
  return motion;
}

std::array<Vector3, 4> positionsAt(const LinearMotion& motion, double t) {
  std::array<Vector3, 4> x;
  for (std::size_t k = 0; k < 4; ++k)
    x[k] = (1.0 - t) * motion.start[k] + t * motion.end[k];
  return x;
}

}  // namespace

TEST_CASE("point-triangle closest points match dense sampling, degenerate triangles included",
          "[geometry][proximity]") {
  Random random(11);
  for (int trial = 0; trial < 250; ++trial) {
    const int shape = trial % 5;
    const std::array<Vector3, 3> t = randomTriangle(random, shape);
    // Half the points near the triangle's plane, where the interior case is hit.
    Vector3 point = random.point(1.5);
    if (trial % 2 == 0)
      point = (t[0] + t[1] + t[2]) / 3.0 + 0.8 * (t[1] - t[0]) * random.uniform(-1, 1) +
              0.8 * (t[2] - t[0]) * random.uniform(-1, 1) + 0.05 * random.point(1.0);
    CAPTURE(trial, shape, point.transpose(), t[0].transpose(), t[1].transpose(), t[2].transpose());
    const PointTriangleProximity result = pointTriangleProximity(point, t[0], t[1], t[2]);
    const auto& w = result.barycentric;
    for (double weight : w) {
      CHECK(weight >= 0.0);
      CHECK(weight <= 1.0);
    }
    CHECK(w[0] + w[1] + w[2] == Approx(1.0).margin(1e-12));
    CHECK((result.closest - (w[0] * t[0] + w[1] * t[1] + w[2] * t[2])).norm() < 1e-12);
    CHECK(std::abs(result.distance - (point - result.closest).norm()) < 1e-12);
    const int steps = 160;
    const double sampled = sampledPointTriangleDistance(point, t, steps);
    CHECK(result.distance <= sampled + 1e-12);  // never worse than any point of the triangle
    CHECK(sampled <= result.distance + diameter(t) / steps + 1e-12);
  }
}

TEST_CASE("point-triangle: the interior, an edge and a corner of a known triangle",
          "[geometry][proximity]") {
  const Vector3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const PointTriangleProximity inside = pointTriangleProximity(Vector3(0.2, 0.3, 0.5), a, b, c);
  CHECK(inside.distance == Approx(0.5));
  CHECK(inside.barycentric[1] == Approx(0.2));
  CHECK(inside.barycentric[2] == Approx(0.3));
  const PointTriangleProximity edge = pointTriangleProximity(Vector3(0.5, -2.0, 0.0), a, b, c);
  CHECK(edge.distance == Approx(2.0));
  CHECK(edge.barycentric[0] == Approx(0.5));
  const PointTriangleProximity corner = pointTriangleProximity(Vector3(-1, -1, 0), a, b, c);
  CHECK(corner.distance == Approx(std::sqrt(2.0)));
  CHECK(corner.barycentric[0] == Approx(1.0));
}

TEST_CASE("segment-segment closest points match dense sampling, parallel and degenerate included",
          "[geometry][proximity]") {
  Random random(12);
  for (int trial = 0; trial < 240; ++trial) {
    const int shape = trial % 8;
    Vector3 p0 = random.point(1.0), p1 = random.point(1.0);
    Vector3 q0 = random.point(1.0), q1 = random.point(1.0);
    const Vector3 direction = p1 - p0;
    switch (shape) {
      case 1:  // parallel, offset
        q0 = p0 + random.point(0.5);
        q1 = q0 + random.uniform(-1.5, 1.5) * direction;
        break;
      case 2:  // collinear, overlapping or not
        q0 = p0 + random.uniform(-1.0, 2.0) * direction;
        q1 = p0 + random.uniform(-1.0, 2.0) * direction;
        break;
      case 3:  // first has zero length
        p1 = p0;
        break;
      case 4:  // both have zero length
        p1 = p0;
        q1 = q0;
        break;
      case 5: {  // crossing at a constructed point
        const Vector3 meet = p0 + random.uniform(0.1, 0.9) * direction;
        const Vector3 other = random.point(1.0);
        q0 = meet - random.uniform(0.1, 0.9) * other;
        q1 = q0 + other;
        q1 = meet + (meet - q0) * random.uniform(0.2, 2.0);
        break;
      }
      case 6:  // nearly parallel
        q0 = p0 + random.point(0.3);
        q1 = q0 + direction + 1e-7 * random.point(1.0);
        break;
      default:
        break;
    }
    CAPTURE(trial, shape);
    const SegmentSegmentProximity result = segmentSegmentProximity(p0, p1, q0, q1);
    CHECK(result.s >= 0.0);
    CHECK(result.s <= 1.0);
    CHECK(result.t >= 0.0);
    CHECK(result.t <= 1.0);
    CHECK((result.onFirst - (p0 + result.s * (p1 - p0))).norm() < 1e-12);
    CHECK((result.onSecond - (q0 + result.t * (q1 - q0))).norm() < 1e-12);
    CHECK(std::abs(result.distance - (result.onFirst - result.onSecond).norm()) < 1e-12);
    const int steps = 300;
    const double sampled = sampledSegmentDistance(p0, p1, q0, q1, steps);
    CHECK(result.distance <= sampled + 1e-12);
    CHECK(sampled <= result.distance + ((p1 - p0).norm() + (q1 - q0).norm()) / steps + 1e-12);
    if (shape == 5)
      CHECK(result.distance < 1e-12);
  }
}

TEST_CASE("segment-segment: perpendicular skew segments and overlapping parallel ones",
          "[geometry][proximity]") {
  const SegmentSegmentProximity skew = segmentSegmentProximity(
      Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0.25, -1, 1), Vector3(0.25, 1, 1));
  CHECK(skew.distance == Approx(1.0));
  CHECK(skew.s == Approx(0.25));
  CHECK(skew.t == Approx(0.5));
  const SegmentSegmentProximity parallel = segmentSegmentProximity(
      Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0.5, 0.2, 0), Vector3(2, 0.2, 0));
  CHECK(parallel.distance == Approx(0.2));
}

TEST_CASE("cubic roots in [0, 1] match constructed roots", "[geometry][cubic]") {
  Random random(13);
  std::array<double, 3> roots{};
  for (int trial = 0; trial < 2000; ++trial) {
    std::array<double, 3> constructed = {random.uniform(-0.5, 1.5), random.uniform(-0.5, 1.5),
                                         random.uniform(-0.5, 1.5)};
    std::sort(constructed.begin(), constructed.end());
    if (constructed[1] - constructed[0] < 1e-3 || constructed[2] - constructed[1] < 1e-3)
      continue;
    // Scales from 1e-9 to 1e3: the root finder must not depend on units.
    const double scale = std::pow(10.0, random.uniform(-9.0, 3.0)) * (trial % 2 == 0 ? 1.0 : -1.0);
    const double r0 = constructed[0], r1 = constructed[1], r2 = constructed[2];
    const int count = cubicRootsInUnitInterval(scale, -scale * (r0 + r1 + r2),
                                               scale * (r0 * r1 + r0 * r2 + r1 * r2),
                                               -scale * r0 * r1 * r2, roots);
    std::vector<double> expected;
    for (double r : constructed)
      if (r >= 0.0 && r <= 1.0)
        expected.push_back(r);
    CAPTURE(trial, r0, r1, r2, scale);
    REQUIRE(count == static_cast<int>(expected.size()));
    for (int i = 0; i < count; ++i)
      CHECK(roots[static_cast<std::size_t>(i)] ==
            Approx(expected[static_cast<std::size_t>(i)]).margin(1e-10));
  }
}

TEST_CASE("cubic roots: lower degrees, double, triple and near-double roots, interval ends",
          "[geometry][cubic]") {
  std::array<double, 3> roots{};
  SECTION("quadratic (t - 0.2)(t - 0.7)") {
    REQUIRE(cubicRootsInUnitInterval(0.0, 1.0, -0.9, 0.14, roots) == 2);
    CHECK(roots[0] == Approx(0.2));
    CHECK(roots[1] == Approx(0.7));
  }
  SECTION("a vanishing cubic term beside a quadratic: (1e-14 t + 1)(t - 0.2)(t - 0.7)") {
    REQUIRE(cubicRootsInUnitInterval(1e-14, 1.0 - 0.9e-14, -0.9 + 0.14e-14, 0.14, roots) == 2);
    CHECK(roots[0] == Approx(0.2));
    CHECK(roots[1] == Approx(0.7));
  }
  SECTION("linear and constant") {
    REQUIRE(cubicRootsInUnitInterval(0.0, 0.0, 2.0, -1.0, roots) == 1);
    CHECK(roots[0] == Approx(0.5));
    CHECK(cubicRootsInUnitInterval(0.0, 0.0, 0.0, 3.0, roots) == 0);
    CHECK(cubicRootsInUnitInterval(0.0, 0.0, 0.0, 0.0, roots) ==
          0);  // documented: no isolated root
  }
  SECTION("double root at 0.4 beside a simple root at 0.9: (t - 0.4)^2 (t - 0.9)") {
    const int count = cubicRootsInUnitInterval(1.0, -1.7, 0.88, -0.144, roots);
    REQUIRE(count == 2);
    CHECK(roots[0] == Approx(0.4).margin(1e-7));
    CHECK(roots[1] == Approx(0.9).margin(1e-10));
  }
  SECTION(
      "random double roots, whose rounded coefficients may leave the minimum a hair above zero") {
    Random random(18);
    for (int trial = 0; trial < 500; ++trial) {
      const double r = random.uniform(0.05, 0.95), other = random.uniform(1.5, 3.0);
      const double scale = trial % 2 == 0 ? 1.0 : -1.0;
      const int count = cubicRootsInUnitInterval(scale, -scale * (2.0 * r + other),
                                                 scale * (r * r + 2.0 * r * other),
                                                 -scale * r * r * other, roots);
      CAPTURE(trial, r);
      REQUIRE(count >= 1);
      CHECK(roots[0] == Approx(r).margin(1e-6));
    }
  }
  SECTION("triple root (t - 0.3)^3") {
    const int count = cubicRootsInUnitInterval(1.0, -0.9, 0.27, -0.027, roots);
    REQUIRE(count >= 1);
    for (int i = 0; i < count; ++i)
      CHECK(roots[static_cast<std::size_t>(i)] == Approx(0.3).margin(1e-4));
  }
  SECTION("near-double roots are not both lost") {
    for (double separation : {1e-3, 1e-5, 1e-7, 1e-9}) {
      const double r0 = 0.5, r1 = 0.5 + separation, r2 = -1.0;
      const int count = cubicRootsInUnitInterval(1.0, -(r0 + r1 + r2), r0 * r1 + r0 * r2 + r1 * r2,
                                                 -r0 * r1 * r2, roots);
      CAPTURE(separation);
      REQUIRE(count >= 1);
      CHECK(roots[0] == Approx(0.5).margin(1e-6));
      if (separation >= 1e-5) {
        REQUIRE(count == 2);
        CHECK(roots[1] == Approx(r1).margin(1e-9));
      }
    }
  }
  SECTION("roots exactly at both ends: t (t - 0.5)(t - 1)") {
    REQUIRE(cubicRootsInUnitInterval(1.0, -1.5, 0.5, 0.0, roots) == 3);
    CHECK(roots[0] == 0.0);
    CHECK(roots[1] == Approx(0.5));
    CHECK(roots[2] == Approx(1.0));
  }
}

TEST_CASE("continuous vertex-triangle: constructed crossings, near misses and grazing",
          "[geometry][ccd]") {
  const double tolerance = 1e-6;
  const Vector3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  SECTION("a vertex through a still triangle's interior") {
    const double t = vertexTriangleCrossing(
        motionOf({Vector3(0.2, 0.3, 1), a, b, c}, {Vector3(0.2, 0.3, -1), a, b, c}), tolerance);
    CHECK(t == Approx(0.5).margin(1e-12));
  }
  SECTION("a vertex passing the plane just outside an edge: in within the tolerance, out beyond") {
    auto pass = [&](double outside, double tol) {
      return vertexTriangleCrossing(
          motionOf({Vector3(-outside, 0.3, 1), a, b, c}, {Vector3(-outside, 0.3, -1), a, b, c}),
          tol);
    };
    CHECK(pass(0.5e-6, tolerance) == Approx(0.5));
    CHECK(pass(1e-5, tolerance) < 0.0);
    CHECK(pass(0.5e-6, 1e-7) < 0.0);
  }
  SECTION("a vertex that stays on one side") {
    CHECK(vertexTriangleCrossing(
              motionOf({Vector3(0.2, 0.3, 1), a, b, c}, {Vector3(0.2, 0.3, 0.01), a, b, c}),
              tolerance) < 0.0);
  }
  SECTION("grazing: a tilting triangle touches the vertex at t = 1/4 and turns back") {
    // Corner (0, 1, z) rises with z = 2t - 1, so the plane's height under the vertex, which moves
    // from y = -1 to 1, is (2t - 1) t: lowest, -1/8, at t = 1/4. A double root of the cubic.
    auto graze = [&](double height) {
      return vertexTriangleCrossing(
          motionOf(
              {Vector3(0, -1, height), Vector3(-1, -1, 0), Vector3(1, -1, 0), Vector3(0, 1, -1)},
              {Vector3(0, 1, height), Vector3(-1, -1, 0), Vector3(1, -1, 0), Vector3(0, 1, 1)}),
          tolerance);
    };
    CHECK(graze(-0.125) == Approx(0.25).margin(1e-6));
    CHECK(graze(-0.125 - 1e-7) == Approx(0.25).margin(1e-3));  // a near miss counts
    CHECK(graze(-0.125 - 1e-3) < 0.0);
  }
  SECTION("coplanar throughout: sliding into the triangle in its plane, and past it") {
    const double into = vertexTriangleCrossing(
        motionOf({Vector3(-1, 0.3, 0), a, b, c}, {Vector3(1, 0.3, 0), a, b, c}), tolerance);
    CHECK(into >= 0.5 - 1e-6);  // reaches the edge x = 0 at t = 0.5
    CHECK(into <= 0.5 + 1e-9);
    CHECK(vertexTriangleCrossing(
              motionOf({Vector3(-1, 1.5, 0), a, b, c}, {Vector3(1, 1.5, 0), a, b, c}), tolerance) <
          0.0);
  }
}

namespace {

// A motion of four points at random velocities over the step [0, 1] that puts them at `at` at
// time `crossing`.
LinearMotion motionThrough(const std::array<Vector3, 4>& at, double crossing, Random& random) {
  std::array<Vector3, 4> start, end;
  for (std::size_t k = 0; k < 4; ++k) {
    const Vector3 velocity = random.point(1.0);
    start[k] = at[k] - crossing * velocity;
    end[k] = at[k] + (1.0 - crossing) * velocity;
  }
  return motionOf(start, end);
}

}  // namespace

TEST_CASE("continuous vertex-triangle finds random constructed crossings no later than built",
          "[geometry][ccd]") {
  Random random(14);
  const double tolerance = 1e-6;
  for (int trial = 0; trial < 500; ++trial) {
    const double crossing = random.uniform(0.05, 0.95);
    std::array<Vector3, 4> at = {Vector3::Zero(), random.point(1.0), random.point(1.0),
                                 random.point(1.0)};
    double w1 = random.uniform(0.05, 0.9), w2 = random.uniform(0.05, 0.9);
    if (w1 + w2 > 0.95)
      w1 = 0.95 - w2 * 0.5, w2 *= 0.5;
    at[0] = (1.0 - w1 - w2) * at[1] + w1 * at[2] + w2 * at[3];
    const LinearMotion motion = motionThrough(at, crossing, random);
    const double found = vertexTriangleCrossing(motion, tolerance);
    CAPTURE(trial, crossing, found);
    REQUIRE(found >= 0.0);
    CHECK(found <= crossing + 1e-9);
    const auto x = positionsAt(motion, found);
    CHECK(pointTriangleProximity(x[0], x[1], x[2], x[3]).distance <= tolerance * 1.001);
  }
}

TEST_CASE("continuous tests agree with fine time sampling on random motions", "[geometry][ccd]") {
  Random random(15);
  const double tolerance = 1e-6;
  const int samples = 4000;
  int crossings[2] = {0, 0}, misses[2] = {0, 0};
  for (int trial = 0; trial < 600; ++trial) {
    const bool edgeEdge = trial % 2 == 1;
    // The first element starts above the second's plane region and ends near or below it.
    std::array<Vector3, 4> start, end;
    for (std::size_t k = 0; k < 4; ++k) {
      start[k] = random.point(0.6);
      end[k] = start[k] + random.point(0.4);
    }
    const std::size_t firstCount = edgeEdge ? 2 : 1;
    if (!edgeEdge) {  // aimed at the triangle, so that about half the motions cross
      start[0] = (start[1] + start[2] + start[3]) / 3.0 + random.point(0.3);
      end[0] = (end[1] + end[2] + end[3]) / 3.0 + random.point(0.3);
    }
    for (std::size_t k = 0; k < firstCount; ++k) {
      start[k].z() += 0.5;
      end[k].z() -= 0.5;
    }
    const LinearMotion motion = motionOf(start, end);
    // Ground truth by sampling: a crossing when the signed distance to the plane (or between the
    // two lines) changes sign between consecutive samples while the projection is well inside;
    // a clear miss when the sampled distance stays above what the motion can hide between samples.
    double speed = 0.0;
    for (std::size_t i = 0; i < firstCount; ++i)
      for (std::size_t j = firstCount; j < 4; ++j)
        speed = std::max(speed, ((end[i] - start[i]) - (end[j] - start[j])).norm());
    bool sampledCrossing = false;
    double smallest = std::numeric_limits<double>::infinity();
    double previousSide = 0.0;
    bool previousInside = false;
    for (int step = 0; step <= samples; ++step) {
      const auto x = positionsAt(motion, static_cast<double>(step) / samples);
      double side = 0.0;
      bool inside = false;
      if (edgeEdge) {
        const Vector3 normal = (x[1] - x[0]).cross(x[3] - x[2]);
        side = normal.dot(x[0] - x[2]);
        const SegmentSegmentProximity near = segmentSegmentProximity(x[0], x[1], x[2], x[3]);
        smallest = std::min(smallest, near.distance);
        inside = near.s > 0.02 && near.s < 0.98 && near.t > 0.02 && near.t < 0.98;
      } else {
        const Vector3 normal = (x[2] - x[1]).cross(x[3] - x[1]);
        side = normal.dot(x[0] - x[1]);
        const PointTriangleProximity near = pointTriangleProximity(x[0], x[1], x[2], x[3]);
        smallest = std::min(smallest, near.distance);
        inside = std::min({near.barycentric[0], near.barycentric[1], near.barycentric[2]}) > 0.02;
      }
      if (step > 0 && inside && previousInside && side * previousSide < 0.0)
        sampledCrossing = true;
      previousSide = side;
      previousInside = inside;
    }
    const bool clearMiss = smallest > 1e-3 + speed / samples;
    if (!sampledCrossing && !clearMiss)
      continue;
    const double found =
        edgeEdge ? edgeEdgeCrossing(motion, tolerance) : vertexTriangleCrossing(motion, tolerance);
    CAPTURE(trial, edgeEdge, smallest, found);
    const int kind = edgeEdge ? 1 : 0;
    if (sampledCrossing) {
      ++crossings[kind];
      CHECK(found >= 0.0);
    } else {
      ++misses[kind];
      CHECK(found < 0.0);
    }
  }
  CHECK(crossings[0] >= 30);
  CHECK(crossings[1] >= 30);
  CHECK(misses[0] >= 30);
  CHECK(misses[1] >= 30);
}

TEST_CASE("continuous edge-edge: crossing edges, near misses past an end, coplanar slides",
          "[geometry][ccd]") {
  const double tolerance = 1e-6;
  const Vector3 a0(-1, 0, 0), a1(1, 0, 0);
  SECTION("an edge sweeping down through another") {
    const double t = edgeEdgeCrossing(motionOf({a0, a1, Vector3(0.3, -1, 1), Vector3(0.3, 1, 1)},
                                               {a0, a1, Vector3(0.3, -1, -1), Vector3(0.3, 1, -1)}),
                                      tolerance);
    CHECK(t == Approx(0.5).margin(1e-12));
  }
  SECTION("passing just beyond the end of the other edge") {
    auto pass = [&](double beyond) {
      const double x = 1.0 + beyond;
      return edgeEdgeCrossing(motionOf({a0, a1, Vector3(x, -1, 1), Vector3(x, 1, 1)},
                                       {a0, a1, Vector3(x, -1, -1), Vector3(x, 1, -1)}),
                              tolerance);
    };
    CHECK(pass(0.5e-6) == Approx(0.5));
    CHECK(pass(1e-4) < 0.0);
  }
  SECTION("random constructed crossings are found no later than built") {
    Random random(16);
    for (int trial = 0; trial < 500; ++trial) {
      const double crossing = random.uniform(0.05, 0.95);
      std::array<Vector3, 4> at = {random.point(1.0), random.point(1.0), Vector3::Zero(),
                                   Vector3::Zero()};
      const Vector3 meet = at[0] + random.uniform(0.05, 0.95) * (at[1] - at[0]);
      const Vector3 direction = random.point(1.0);
      const double t = random.uniform(0.05, 0.95);
      at[2] = meet - t * direction;
      at[3] = meet + (1.0 - t) * direction;
      const LinearMotion motion = motionThrough(at, crossing, random);
      const double found = edgeEdgeCrossing(motion, tolerance);
      CAPTURE(trial, crossing, found);
      REQUIRE(found >= 0.0);
      CHECK(found <= crossing + 1e-9);
      const auto x = positionsAt(motion, found);
      CHECK(segmentSegmentProximity(x[0], x[1], x[2], x[3]).distance <= tolerance * 1.001);
    }
  }
  SECTION("parallel edges sliding in their common plane: into overlap, and alongside") {
    const double meet = edgeEdgeCrossing(motionOf({a0, a1, Vector3(-1, 1, 0), Vector3(1, 1, 0)},
                                                  {a0, a1, Vector3(-1, -1, 0), Vector3(1, -1, 0)}),
                                         tolerance);
    CHECK(meet >= 0.5 - 1e-6);
    CHECK(meet <= 0.5 + 1e-9);
    CHECK(edgeEdgeCrossing(motionOf({a0, a1, Vector3(-1, 1, 0), Vector3(1, 1, 0)},
                                    {a0, a1, Vector3(3, 0.5, 0), Vector3(5, 0.5, 0)}),
                           tolerance) < 0.0);
  }
}

TEST_CASE("triangle-triangle intersection: crossing, touching, disjoint, coplanar",
          "[geometry][intersection]") {
  const Vector3 a0(0, 0, 0), a1(1, 0, 0), a2(0, 1, 0);
  SECTION("one triangle piercing another") {
    CHECK(trianglesIntersect(a0, a1, a2, Vector3(0.2, 0.2, -1), Vector3(0.3, 0.2, 1),
                             Vector3(0.2, 0.4, 1)));
  }
  SECTION("two triangles crossing through each other's edges (neither has a corner inside)") {
    CHECK(trianglesIntersect(a0, a1, a2, Vector3(0.4, -0.5, -0.5), Vector3(0.4, -0.5, 0.5),
                             Vector3(0.4, 2.0, 0.0)));
  }
  SECTION("touching: a corner on the face, and an edge on an edge, count; a hair apart do not") {
    CHECK(trianglesIntersect(a0, a1, a2, Vector3(0.25, 0.25, 0), Vector3(0.3, 0.2, 1),
                             Vector3(0.2, 0.4, 1)));
    CHECK_FALSE(trianglesIntersect(a0, a1, a2, Vector3(0.25, 0.25, 1e-9), Vector3(0.3, 0.2, 1),
                                   Vector3(0.2, 0.4, 1)));
    // The edge (0.5, -1, -1)-(0.5, 1, 1) meets a's edge y = 0 at (0.5, 0, 0) and passes a's plane
    // outside a elsewhere.
    CHECK(trianglesIntersect(a0, a1, a2, Vector3(0.5, -1, -1), Vector3(0.5, 1, 1),
                             Vector3(0.5, -3, 1)));
    CHECK_FALSE(trianglesIntersect(a0, a1, a2, Vector3(0.5, -1 - 1e-6, -1),
                                   Vector3(0.5, 1 - 1e-6, 1), Vector3(0.5, -3, 1)));
  }
  SECTION("disjoint: apart, and across the other's plane but outside it") {
    CHECK_FALSE(
        trianglesIntersect(a0, a1, a2, Vector3(0, 0, 1), Vector3(1, 0, 1), Vector3(0, 1, 1)));
    CHECK_FALSE(
        trianglesIntersect(a0, a1, a2, Vector3(2, 2, -1), Vector3(2, 3, 1), Vector3(3, 2, 1)));
  }
  SECTION("coplanar (the documented choice): overlapping, touching and contained meet; apart not") {
    CHECK(trianglesIntersect(a0, a1, a2, Vector3(0.5, 0.5, 0), Vector3(-0.5, 0.2, 0),
                             Vector3(0.2, -0.5, 0)));
    CHECK(trianglesIntersect(a0, a1, a2, Vector3(1, 0, 0), Vector3(2, 0, 0), Vector3(2, 1, 0)));
    CHECK(trianglesIntersect(a0, a1, a2, Vector3(0.1, 0.1, 0), Vector3(0.2, 0.1, 0),
                             Vector3(0.1, 0.2, 0)));
    CHECK(trianglesIntersect(Vector3(0.1, 0.1, 0), Vector3(0.2, 0.1, 0), Vector3(0.1, 0.2, 0), a0,
                             a1, a2));
    CHECK_FALSE(trianglesIntersect(a0, a1, a2, Vector3(0.6, 0.6, 0), Vector3(2, 0.6, 0),
                                   Vector3(0.6, 2, 0)));
  }
  SECTION("random pairs split by a plane never meet; random pierced pairs always do") {
    Random random(17);
    for (int trial = 0; trial < 400; ++trial) {
      const Vector3 normal = random.point(1.0).normalized();
      auto onSide = [&](double sign) {
        Vector3 p = random.point(1.0);
        p += (sign * random.uniform(1e-3, 0.5) - normal.dot(p)) * normal;
        return p;
      };
      CHECK_FALSE(
          trianglesIntersect(onSide(1), onSide(1), onSide(1), onSide(-1), onSide(-1), onSide(-1)));
      const std::array<Vector3, 3> t = {random.point(1.0), random.point(1.0), random.point(1.0)};
      const double w1 = random.uniform(0.05, 0.45), w2 = random.uniform(0.05, 0.45);
      const Vector3 inside = (1.0 - w1 - w2) * t[0] + w1 * t[1] + w2 * t[2];
      const Vector3 through = random.point(1.0);
      CHECK(trianglesIntersect(t[0], t[1], t[2], inside - through, inside + through,
                               inside + random.point(1.0)));
    }
  }
}

TEST_CASE("triangle pairs through each other: none on a flat sheet, some on one folded through",
          "[geometry][intersection]") {
  const int resolution = 32;
  const TriangleMesh mesh = makeGridSheet(resolution, 1.0, 1.0, Vector3::Zero(), Vector3::UnitZ());
  const auto asset = ClothAsset::fromMesh(mesh);
  Vector positions(3 * asset->particleCount());
  for (Index i = 0; i < asset->particleCount(); ++i)
    particle(positions, i) = mesh.positions[i];
  CHECK(countIntersectingTrianglePairs(*asset, positions) == 0);

  // Fold the half u > 0.5 back over the other: height y(u) = lift (u - 0.5)(end - u) above the
  // flat half. With end beyond 1 the folded half stays above (no crossing); with end = 0.75 it
  // dives through the flat half along the line x = 0.25.
  auto folded = [&](double end) {
    Vector result = positions;
    for (Index i = 0; i < asset->particleCount(); ++i) {
      const double u = mesh.positions[i].x();
      if (u <= 0.5)
        continue;
      particle(result, i) = Vector3(1.0 - u, 0.8 * (u - 0.5) * (end - u), mesh.positions[i].z());
    }
    return result;
  };
  CHECK(countIntersectingTrianglePairs(*asset, folded(1.5)) == 0);
  const int through = countIntersectingTrianglePairs(*asset, folded(0.75));
  CHECK(through >= 2 * (resolution - 1));  // at least one pair per cell row along the crossing line
  // The same count by testing every pair: the grid broad phase loses nothing.
  const Vector crossed = folded(0.75);
  int allPairs = 0;
  const auto& triangles = asset->triangles();
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (std::size_t j = i + 1; j < triangles.size(); ++j) {
      bool shared = false;
      for (Index p : triangles[i].particles)
        for (Index q : triangles[j].particles)
          shared = shared || p == q;
      if (shared)
        continue;
      const auto& a = triangles[i].particles;
      const auto& b = triangles[j].particles;
      if (trianglesIntersect(particle(crossed, a[0]), particle(crossed, a[1]),
                             particle(crossed, a[2]), particle(crossed, b[0]),
                             particle(crossed, b[1]), particle(crossed, b[2])))
        ++allPairs;
    }
  }
  CHECK(through == allPairs);
}
