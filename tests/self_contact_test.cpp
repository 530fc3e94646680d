// The narrow phase of cloth-cloth contact (self_contact.h): springs between close vertex-triangle
// and edge-edge pairs (checked against testing every pair of elements), the rest-shape filter,
// never pairing elements that share a particle, an output independent of the candidates' order,
// crossings of a sheet moved through another, no allocation once sized, and the cost at 64x64.

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>
#include <random>
#include <set>
#include <tuple>

#include "largesteps/cloth/continuous_collision.h"
#include "largesteps/cloth/proximity.h"
#include "largesteps/cloth/self_contact.h"
#include "triangle_intersection.h"

namespace {
std::atomic<long> allocations{0};
}  // namespace

// Counts allocations, for the steady-state test below.
void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* pointer = std::malloc(size == 0 ? 1 : size))
    return pointer;
  throw std::bad_alloc();
}
void operator delete(void* pointer) noexcept {
  std::free(pointer);
}
void operator delete(void* pointer, std::size_t) noexcept {
  std::free(pointer);
}

using namespace largesteps::cloth;
using Pairs = std::vector<std::pair<Index, Index>>;

namespace {

constexpr double kThickness = 0.004;  // m, the default of ContactSettings

// Two square sheets of `resolution`^2 particles and `size` m, the first in the plane y = 0 and
// the second at y = `height`, shifted in x and z by fractions of a cell so that the edges of one
// cross the other's in projection. The second sheet's particles come after the first's.
TriangleMesh twoSheets(int resolution, double size, double height) {
  const double cell = size / (resolution - 1);
  TriangleMesh mesh = makeGridSheet(resolution, size, size, Vector3::Zero(), Vector3::UnitZ());
  const TriangleMesh top = makeGridSheet(
      resolution, size, size, Vector3(0.3 * cell, height, 0.45 * cell), Vector3::UnitZ());
  const auto offset = static_cast<Index>(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), top.positions.begin(), top.positions.end());
  for (std::size_t i = 0; i < top.triangles.size(); ++i) {
    const auto& t = top.triangles[i];
    mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    mesh.restCoordinates.push_back(top.restCoordinates[i]);
  }
  return mesh;
}

Vector flatten(const ParticleVectors& points) {
  Vector result(3 * static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i)
    particle(result, static_cast<Index>(i)) = points[i];
  return result;
}

// Moves the particles from `first` on by `displacement`.
Vector moved(const Vector& positions, Index first, const Vector3& displacement) {
  Vector result = positions;
  for (Index i = first; 3 * i < result.size(); ++i)
    particle(result, i) += displacement;
  return result;
}

// Every pair of triangles (a < b) whose boxes at any of the given positions, enlarged by
// `margin`, overlap, sharing a particle or not: more than a hierarchy would give.
Pairs candidatePairs(const ClothAsset& asset, const std::vector<const Vector*>& states,
                     double margin) {
  const auto& triangles = asset.triangles();
  std::vector<Vector3> lower(triangles.size(), Vector3::Constant(1e30)),
      upper(triangles.size(), Vector3::Constant(-1e30));
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (const Vector* state : states) {
      for (Index p : triangles[i].particles) {
        lower[i] = lower[i].cwiseMin(Vector3(particle(*state, p)));
        upper[i] = upper[i].cwiseMax(Vector3(particle(*state, p)));
      }
    }
  }
  // Sort and sweep along x.
  std::vector<std::size_t> order(triangles.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return lower[a].x() < lower[b].x(); });
  Pairs pairs;
  for (std::size_t m = 0; m < order.size(); ++m) {
    const std::size_t i = order[m];
    for (std::size_t n = m + 1; n < order.size() && lower[order[n]].x() <= upper[i].x() + margin;
         ++n) {
      const std::size_t j = order[n];
      if ((lower[i].array() > upper[j].array() + margin).any() ||
          (lower[j].array() > upper[i].array() + margin).any())
        continue;
      pairs.emplace_back(static_cast<Index>(std::min(i, j)), static_cast<Index>(std::max(i, j)));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

bool sharesParticle(const std::array<Index, 3>& a, const std::array<Index, 3>& b) {
  for (Index p : a)
    for (Index q : b)
      if (p == q)
        return true;
  return false;
}

Pairs withoutShared(const ClothAsset& asset, const Pairs& pairs) {
  Pairs result;
  for (const auto& [a, b] : pairs) {
    if (!sharesParticle(asset.triangles()[static_cast<std::size_t>(a)].particles,
                        asset.triangles()[static_cast<std::size_t>(b)].particles))
      result.emplace_back(a, b);
  }
  return result;
}

// The 12x12 sheet (cell 2 cm) the fold tests fold over itself, flat in the xz-plane at y = 0.
constexpr double kFoldCell = 0.02;
TriangleMesh foldSheet() {
  const int resolution = 12;
  return makeGridSheet(resolution, kFoldCell * (resolution - 1), kFoldCell * (resolution - 1),
                       Vector3::Zero(), Vector3::UnitZ());
}

bool isVertexTriangle(const ContactSpring& spring) {
  return spring.weights[1] <= 0.0;
}

// Checks every spring's invariants: four distinct particles, unit normal, weights that sum to
// zero (a rigid translation does not change the gap) and a gap equal to sum w_k n . x_k.
void checkSprings(const std::vector<ContactSpring>& springs, const Vector& positions, bool stiff) {
  for (const ContactSpring& spring : springs) {
    CAPTURE(spring.particles[0], spring.particles[1], spring.particles[2], spring.particles[3]);
    CHECK(spring.count == 4);
    CHECK(spring.stiff == stiff);
    CHECK(spring.obstacle == -1);
    CHECK(spring.rest == kThickness);
    CHECK(spring.normal.norm() == Approx(1.0).epsilon(1e-12));
    std::set<Index> distinct(spring.particles.begin(), spring.particles.end());
    CHECK(distinct.size() == 4);
    double sum = 0.0, gap = 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      sum += spring.weights[k];
      gap += spring.weights[k] * spring.normal.dot(particle(positions, spring.particles[k]));
    }
    CHECK(std::abs(sum) < 1e-12);
    CHECK(gap == Approx(spring.gap).margin(1e-12));
  }
}

using VertexTriangleKey = std::pair<Index, Index>;  // vertex, triangle's first particle
using EdgeEdgeKey = std::array<Index, 4>;

// What findSprings must find, by testing every vertex against every triangle and every edge
// against every edge with the proximity functions (tested against sampling in geometry_test).
void expectedSprings(const ClothAsset& asset, const Vector& positions, double thickness,
                     std::set<std::array<Index, 4>>& vertexTriangle,
                     std::set<EdgeEdgeKey>& edgeEdge) {
  const auto& rest = asset.restPositions();
  for (const TriangleConstants& triangle : asset.triangles()) {
    const auto& t = triangle.particles;
    for (Index v = 0; v < asset.particleCount(); ++v) {
      if (v == t[0] || v == t[1] || v == t[2])
        continue;
      const double distance =
          pointTriangleProximity(particle(positions, v), particle(positions, t[0]),
                                 particle(positions, t[1]), particle(positions, t[2]))
              .distance;
      const double atRest =
          pointTriangleProximity(rest[v], rest[t[0]], rest[t[1]], rest[t[2]]).distance;
      if (distance < thickness && atRest >= 1.5 * thickness)
        vertexTriangle.insert({v, t[0], t[1], t[2]});
    }
  }
  const auto& edges = asset.edges();
  for (std::size_t i = 0; i < edges.size(); ++i) {
    for (std::size_t j = i + 1; j < edges.size(); ++j) {
      const auto& a = edges[i];
      const auto& b = edges[j];
      if (a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1])
        continue;
      const SegmentSegmentProximity near =
          segmentSegmentProximity(particle(positions, a[0]), particle(positions, a[1]),
                                  particle(positions, b[0]), particle(positions, b[1]));
      const double atRest =
          segmentSegmentProximity(rest[a[0]], rest[a[1]], rest[b[0]], rest[b[1]]).distance;
      if (near.distance < thickness && near.s > 0.0 && near.s < 1.0 && near.t > 0.0 &&
          near.t < 1.0 && atRest >= 1.5 * thickness)
        edgeEdge.insert({a[0], a[1], b[0], b[1]});
    }
  }
}

void compareWithEveryPair(const ClothAsset& asset, const std::vector<ContactSpring>& springs,
                          const Vector& positions, double thickness) {
  std::set<std::array<Index, 4>> expectedVertexTriangle, foundVertexTriangle;
  std::set<EdgeEdgeKey> expectedEdgeEdge, foundEdgeEdge;
  expectedSprings(asset, positions, thickness, expectedVertexTriangle, expectedEdgeEdge);
  for (const ContactSpring& spring : springs)
    (isVertexTriangle(spring) ? foundVertexTriangle : foundEdgeEdge).insert(spring.particles);
  CHECK(foundVertexTriangle.size() + foundEdgeEdge.size() == springs.size());  // no repeats
  CHECK(foundVertexTriangle == expectedVertexTriangle);
  CHECK(foundEdgeEdge == expectedEdgeEdge);
}

bool sameSprings(const std::vector<ContactSpring>& a, const std::vector<ContactSpring>& b) {
  if (a.size() != b.size())
    return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].particles != b[i].particles || a[i].weights != b[i].weights ||
        a[i].normal != b[i].normal || a[i].gap != b[i].gap || a[i].stiff != b[i].stiff)
      return false;
  }
  return true;
}

}  // namespace

TEST_CASE("parallel sheets closer than the thickness get springs with the right normals",
          "[self_contact]") {
  const int resolution = 8;
  const double size = 0.1;
  // The rest shape keeps the sheets far apart, so the rest filter leaves every pair in.
  const auto asset = ClothAsset::fromMesh(twoSheets(resolution, size, 0.5));
  const Index top = resolution * resolution;
  const Vector far = flatten(asset->restPositions());
  const Vector near = moved(far, top, Vector3(0, 0.003 - 0.5, 0));  // 3 mm apart
  const Pairs pairs = withoutShared(*asset, candidatePairs(*asset, {&near}, kThickness));
  SelfContact contact;
  std::vector<ContactSpring> springs;
  contact.findSprings(*asset, pairs, near, near, kThickness, springs);
  REQUIRE(!springs.empty());
  checkSprings(springs, near, true);
  compareWithEveryPair(*asset, springs, near, kThickness);
  int vertexTriangle = 0, edgeEdge = 0;
  for (const ContactSpring& spring : springs) {
    CAPTURE(spring.particles[0], spring.particles[2], spring.normal.transpose());
    CHECK(spring.gap >= 0.003 - 1e-12);
    CHECK(spring.gap < kThickness);
    if (isVertexTriangle(spring)) {
      ++vertexTriangle;
      CHECK(spring.weights[0] == 1.0);
      // From the triangle to the vertex: up for a vertex of the top sheet.
      const double up = spring.particles[0] >= top ? 1.0 : -1.0;
      CHECK(up * spring.normal.y() > 0.0);
      if (spring.gap < 0.003 + 1e-12)
        CHECK(up * spring.normal.y() == Approx(1.0));
    } else {
      ++edgeEdge;
      // The first edge has the smaller particles: the bottom sheet's, so the normal points down.
      CHECK(spring.particles[1] < top);
      CHECK(spring.particles[2] >= top);
      CHECK(spring.normal.y() < 0.0);
      const double s = spring.weights[1], t = -spring.weights[3];
      CHECK(spring.weights[0] == Approx(1.0 - s));
      CHECK(spring.weights[2] == Approx(-(1.0 - t)));
    }
  }
  CHECK(vertexTriangle >=
        2 * (resolution - 2) * (resolution - 2));  // every inner vertex, both ways
  CHECK(edgeEdge > 0);

  const Vector apart = moved(far, top, Vector3(0, 0.005 - 0.5, 0));  // 5 mm: no spring
  springs.clear();
  contact.findSprings(*asset, withoutShared(*asset, candidatePairs(*asset, {&apart}, kThickness)),
                      apart, apart, kThickness, springs);
  CHECK(springs.empty());
}

TEST_CASE("springs on a sheet folded onto itself match testing every pair", "[self_contact]") {
  // A 12x12 sheet (cell 2 cm) folded back over itself 3 mm above: pairs across the fold,
  // neighbours near it (removed by the rest filter), springs in both layers' directions. The
  // crease runs between two columns, or along column 5, where particles of column 6 lie over
  // column 4: their pairs with the triangles of cells 4-5 share no particle, but the owners do
  // (the narrow phase's fallback path).
  const double cell = kFoldCell;
  const TriangleMesh mesh = foldSheet();
  const auto asset = ClothAsset::fromMesh(mesh);
  for (const double crease : {5.5 * cell, 5.0 * cell}) {
    Vector positions = flatten(mesh.positions);
    for (Index i = 0; i < asset->particleCount(); ++i) {
      const double u = mesh.positions[i].x();
      if (u > crease + 1e-9)
        particle(positions, i) = Vector3(2.0 * crease - u, 0.003, mesh.positions[i].z());
    }
    // As a hierarchy gives them (no pair sharing a particle), and with such pairs too.
    const Pairs all = candidatePairs(*asset, {&positions}, kThickness);
    for (const Pairs& pairs : {withoutShared(*asset, all), all}) {
      CAPTURE(crease, pairs.size());
      SelfContact contact;
      std::vector<ContactSpring> springs;
      contact.findSprings(*asset, pairs, positions, positions, kThickness, springs);
      REQUIRE(!springs.empty());
      checkSprings(springs, positions, true);
      compareWithEveryPair(*asset, springs, positions, kThickness);
    }
  }
}

TEST_CASE("the rest filter: pairs that touch in the rest shape are never paired",
          "[self_contact]") {
  const int resolution = 6;
  const Index top = resolution * resolution;
  // Rest 5 mm apart (below 1.5 x 4 mm): moved to 3 mm, still no spring. Rest 7 mm: springs.
  for (const double restGap : {0.005, 0.007}) {
    const auto asset = ClothAsset::fromMesh(twoSheets(resolution, 0.1, restGap));
    const Vector positions =
        moved(flatten(asset->restPositions()), top, Vector3(0, 0.003 - restGap, 0));
    SelfContact contact;
    std::vector<ContactSpring> springs;
    contact.findSprings(*asset, candidatePairs(*asset, {&positions}, kThickness), positions,
                        positions, kThickness, springs);
    CAPTURE(restGap);
    if (restGap < 1.5 * kThickness) {
      CHECK(springs.empty());
    } else {
      CHECK(!springs.empty());
    }
  }
}

TEST_CASE("elements sharing a particle are never paired", "[self_contact]") {
  // With zero thickness the rest filter removes nothing, so a pair sharing a particle (always at
  // distance zero) would be reported as crossing; every candidate pair, adjacent ones included.
  const TriangleMesh mesh = makeGridSheet(6, 0.1, 0.1, Vector3::Zero(), Vector3::UnitZ());
  const auto asset = ClothAsset::fromMesh(mesh);
  const Vector start = flatten(mesh.positions);
  const Vector end = moved(start, 0, Vector3(0.01, -0.02, 0.005));
  Pairs all;
  for (Index a = 0; a < static_cast<Index>(asset->triangles().size()); ++a)
    for (Index b = a + 1; b < static_cast<Index>(asset->triangles().size()); ++b)
      all.emplace_back(a, b);
  SelfContact contact;
  std::vector<ContactSpring> crossings, springs;
  CHECK(contact.findCrossings(*asset, all, start, end, 0.0, crossings) == 0);
  CHECK(crossings.empty());
  // And with a thickness, springs never name a particle twice (checkSprings) on a crumpled sheet.
  Vector crumpled = start;
  for (Index i = 0; i < asset->particleCount(); ++i)
    particle(crumpled, i).y() = 0.004 * std::sin(7.0 * i);
  contact.findSprings(*asset, all, crumpled, crumpled, 0.01, springs);
  for (const ContactSpring& spring : springs) {
    std::set<Index> distinct(spring.particles.begin(), spring.particles.end());
    CHECK(distinct.size() == 4);
  }
}

TEST_CASE("the output does not depend on the order, repeats or orientation of the candidates",
          "[self_contact]") {
  const int resolution = 8;
  const auto asset = ClothAsset::fromMesh(twoSheets(resolution, 0.1, 0.5));
  const Index top = resolution * resolution;
  const Vector far = flatten(asset->restPositions());
  const Vector start = moved(far, top, Vector3(0, 0.003 - 0.5, 0));
  const Vector end = moved(far, top, Vector3(0.001, -0.003 - 0.5, 0));
  const Pairs pairs = candidatePairs(*asset, {&start, &end}, kThickness);
  SelfContact contact;
  std::vector<ContactSpring> springs, crossings;
  contact.findSprings(*asset, pairs, start, start, kThickness, springs);
  contact.findCrossings(*asset, pairs, start, end, kThickness, crossings);
  REQUIRE(!springs.empty());
  REQUIRE(!crossings.empty());
  std::mt19937 engine(3);
  for (int shuffle = 0; shuffle < 3; ++shuffle) {
    Pairs scrambled = pairs;
    for (std::size_t i = 0; i < scrambled.size(); i += 3)
      std::swap(scrambled[i].first, scrambled[i].second);
    scrambled.insert(scrambled.end(), pairs.begin(),
                     pairs.begin() + static_cast<long>(pairs.size() / 2));
    std::shuffle(scrambled.begin(), scrambled.end(), engine);
    std::vector<ContactSpring> again, crossedAgain;
    contact.findSprings(*asset, scrambled, start, start, kThickness, again);
    contact.findCrossings(*asset, scrambled, start, end, kThickness, crossedAgain);
    CHECK(sameSprings(springs, again));
    CHECK(sameSprings(crossings, crossedAgain));
  }
}

TEST_CASE("springs at a step's end from the step's swept candidates are those of the end's own",
          "[self_contact]") {
  // The contact stage finds the springs after an accepted step from the pairs its crossing
  // check gathered over the step (boxes swept from start to end, grown by half the thickness):
  // a superset of the end's own candidates, which must give the same springs, bit for bit.
  const double cell = kFoldCell;
  const TriangleMesh mesh = foldSheet();
  const auto asset = ClothAsset::fromMesh(mesh);
  const double crease = 5.5 * cell;
  Vector start = flatten(mesh.positions), end = start;
  for (Index i = 0; i < asset->particleCount(); ++i) {
    const double u = mesh.positions[i].x();
    if (u > crease + 1e-9) {
      // The upper layer comes down from 2 cm to 3 mm over the step and slides 1 cm.
      particle(start, i) = Vector3(2.0 * crease - u, 0.02, mesh.positions[i].z());
      particle(end, i) = Vector3(2.0 * crease - u + 0.01, 0.003, mesh.positions[i].z());
    }
  }
  const Pairs swept = withoutShared(*asset, candidatePairs(*asset, {&start, &end}, kThickness));
  const Pairs own = withoutShared(*asset, candidatePairs(*asset, {&end}, kThickness));
  REQUIRE(swept.size() > own.size());
  SelfContact contact;
  std::vector<ContactSpring> fromSwept, fromOwn;
  contact.findSprings(*asset, swept, end, start, kThickness, fromSwept);
  contact.findSprings(*asset, own, end, start, kThickness, fromOwn);
  REQUIRE(!fromOwn.empty());
  CHECK(sameSprings(fromSwept, fromOwn));
  // The growth is what makes it a superset: swept with the crossing test's 1e-6 m only, the
  // layers' pairs 3 mm apart at the end are missing.
  const Pairs tight = withoutShared(*asset, candidatePairs(*asset, {&start, &end}, 2e-6));
  std::vector<ContactSpring> fromTight;
  contact.findSprings(*asset, tight, end, start, kThickness, fromTight);
  CHECK(fromTight.size() < fromOwn.size());
}

TEST_CASE("a vertex exactly on a triangle takes the normal of the side it came from",
          "[self_contact]") {
  // One triangle in y = 0 and a second, separate triangle with a corner on the first's face.
  TriangleMesh mesh;
  mesh.positions = {Vector3(0, 0, 0),         Vector3(0.1, 0, 0),       Vector3(0, 0, 0.1),
                    Vector3(0.02, 0.5, 0.02), Vector3(0.12, 0.5, 0.02), Vector3(0.02, 0.5, 0.12)};
  mesh.triangles = {{0, 2, 1}, {3, 5, 4}};
  const std::array<Vector2, 3> rest = {Vector2(0, 0), Vector2(0.1, 0), Vector2(0, 0.1)};
  mesh.restCoordinates = {rest, rest};
  const auto asset = ClothAsset::fromMesh(mesh);
  Vector positions = flatten(mesh.positions);
  for (Index i = 3; i < 6; ++i)
    particle(positions, i).y() = 0.0;  // corner 3 lies on triangle 0
  particle(positions, 4).y() = 0.05;
  particle(positions, 5).y() = 0.05;
  const Pairs pairs = {{0, 1}};
  for (const double side : {1.0, -1.0}) {
    Vector reference = positions;
    particle(reference, 3).y() = 0.01 * side;
    SelfContact contact;
    std::vector<ContactSpring> springs;
    contact.findSprings(*asset, pairs, positions, reference, kThickness, springs);
    const auto found =
        std::find_if(springs.begin(), springs.end(), [](const ContactSpring& spring) {
          return spring.particles[0] == 3 && spring.particles[1] == 0;
        });
    CAPTURE(side);
    REQUIRE(found != springs.end());
    CHECK(found->gap == Approx(0.0).margin(1e-12));
    CHECK(found->normal.y() == Approx(side));
  }
}

TEST_CASE("crossings are found for a sheet moved through another, and only then",
          "[self_contact]") {
  const int resolution = 8;
  const auto asset = ClothAsset::fromMesh(twoSheets(resolution, 0.1, 0.5));
  const Index top = resolution * resolution;
  const Vector far = flatten(asset->restPositions());
  const Vector above = moved(far, top, Vector3(0, 0.02 - 0.5, 0));
  const Vector below = moved(far, top, Vector3(0.002, -0.02 - 0.5, 0.001));
  SelfContact contact;
  std::vector<ContactSpring> crossings;
  const Pairs pairs = withoutShared(*asset, candidatePairs(*asset, {&above, &below}, kThickness));
  const int count = contact.findCrossings(*asset, pairs, above, below, kThickness, crossings);
  CHECK(count == static_cast<int>(crossings.size()));
  REQUIRE(count > 0);
  checkSprings(crossings, above, false);
  // Every crossing pair, by running the continuous tests on every element pair.
  std::set<std::array<Index, 4>> expected, found;
  LinearMotion motion;
  auto load = [&](const std::array<Index, 4>& p) {
    for (std::size_t k = 0; k < 4; ++k) {
      motion.start[k] = particle(above, p[k]);
      motion.end[k] = particle(below, p[k]);
    }
  };
  for (const TriangleConstants& triangle : asset->triangles()) {
    const auto& t = triangle.particles;
    const Index first = t[0] < top ? top : 0;  // vertices of the other sheet
    for (Index v = first; v < first + top; ++v) {
      load({v, t[0], t[1], t[2]});
      if (vertexTriangleCrossing(motion, 1e-6) >= 0.0)
        expected.insert({v, t[0], t[1], t[2]});
    }
  }
  for (const auto& a : asset->edges()) {
    for (const auto& b : asset->edges()) {
      if (a[0] >= top || b[0] < top)
        continue;
      load({a[0], a[1], b[0], b[1]});
      if (edgeEdgeCrossing(motion, 1e-6) >= 0.0)
        expected.insert({a[0], a[1], b[0], b[1]});
    }
  }
  for (const ContactSpring& crossing : crossings) {
    found.insert(crossing.particles);
    CAPTURE(crossing.particles[0], crossing.particles[2]);
    // The side each first element was on at the start: a top vertex above the bottom triangle,
    // a bottom vertex or bottom edge below the top sheet.
    const bool firstOnTop = crossing.particles[0] >= top;
    CHECK((firstOnTop ? 1.0 : -1.0) * crossing.normal.y() > 0.0);
    CHECK(crossing.gap > 0.0);
  }
  CHECK(found == expected);

  // Moving down to 1 cm, or sliding sideways 3 mm apart, crosses nothing.
  for (const Vector3& endOffset : {Vector3(0, 0.01, 0), Vector3(0.03, 0.003, 0.02)}) {
    const Vector start =
        endOffset.y() > 0.005 ? above : moved(far, top, Vector3(0, 0.003 - 0.5, 0));
    const Vector end = moved(far, top, endOffset - Vector3(0, 0.5, 0));
    std::vector<ContactSpring> none;
    CHECK(contact.findCrossings(*asset, candidatePairs(*asset, {&start, &end}, kThickness), start,
                                end, kThickness, none) == 0);
  }
}

TEST_CASE("once sized, finding springs and crossings allocates nothing", "[self_contact]") {
  const int resolution = 8;
  const auto asset = ClothAsset::fromMesh(twoSheets(resolution, 0.1, 0.5));
  const Index top = resolution * resolution;
  const Vector far = flatten(asset->restPositions());
  const Vector start = moved(far, top, Vector3(0, 0.003 - 0.5, 0));
  const Vector end = moved(far, top, Vector3(0, -0.003 - 0.5, 0));
  const Pairs pairs = candidatePairs(*asset, {&start, &end}, kThickness);
  SelfContact contact;
  std::vector<ContactSpring> springs, crossings;
  for (int round = 0; round < 2; ++round) {
    springs.clear();
    crossings.clear();
    const long before = allocations.load();
    contact.findSprings(*asset, pairs, start, start, kThickness, springs);
    contact.findCrossings(*asset, pairs, start, end, kThickness, crossings);
    const long during = allocations.load() - before;
    CAPTURE(round);
    if (round == 0)
      CHECK(during > 0);  // the counter sees the first sizing
    if (round == 1)
      CHECK(during == 0);
  }
  CHECK(!springs.empty());
  CHECK(!crossings.empty());
}

TEST_CASE("a 64x64 sheet folded onto itself: springs between its layers, no crossing as the top "
          "layer sinks",
          "[self_contact]") {
  // Half of a 1 m sheet folded back over the other half with a 3 mm gap (a fold of radius
  // 1.5 mm): the case where every triangle of the top layer has candidates below it. What this
  // costs is the benchmark's business (`largesteps bench`, the fold's collide column), not a
  // test's: no test times anything.
  const int resolution = 64;
  const TriangleMesh mesh = makeGridSheet(resolution, 1.0, 1.0, Vector3::Zero(), Vector3::UnitZ());
  const auto asset = ClothAsset::fromMesh(mesh);
  const double radius = 0.0015;
  const double pi = std::acos(-1.0);
  Vector start = flatten(mesh.positions);
  for (Index i = 0; i < asset->particleCount(); ++i) {
    const double s = mesh.positions[i].x() - 0.5;  // arc length past the fold line, m
    if (s <= 0.0)
      continue;
    const double z = mesh.positions[i].z();
    if (s < pi * radius) {
      particle(start, i) =
          Vector3(0.5 + radius * std::sin(s / radius), radius * (1.0 - std::cos(s / radius)), z);
    } else {
      particle(start, i) = Vector3(0.5 - (s - pi * radius), 2.0 * radius, z);
    }
  }
  // The top layer sinks by 1 mm over the step: no crossing.
  Vector end = start;
  for (Index i = 0; i < asset->particleCount(); ++i)
    if (particle(start, i).y() > radius)
      particle(end, i).y() -= 0.001;
  const Pairs proximity = withoutShared(*asset, candidatePairs(*asset, {&start}, kThickness));
  const Pairs swept = withoutShared(*asset, candidatePairs(*asset, {&start, &end}, kThickness));
  SelfContact contact;
  std::vector<ContactSpring> springs, crossings;
  contact.findSprings(*asset, proximity, start, start, kThickness, springs);
  const int crossingCount = contact.findCrossings(*asset, swept, start, end, kThickness, crossings);
  CAPTURE(proximity.size(), swept.size());
  CHECK(springs.size() > 1000);
  CHECK(crossingCount == 0);
  CHECK(largesteps::testing::countIntersectingTrianglePairs(*asset, end) == 0);
}
