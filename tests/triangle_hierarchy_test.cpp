// The FCL triangle hierarchy finds exactly the triangle pairs a brute-force test of every pair
// finds (boxes grown by the margin, pairs sharing a particle left out), on flat, crumpled and
// folded sheets and on a mesh of two pieces, after large motion of a tree built flat, and for
// swept boxes; and a query allocates nothing once its buffers have grown. Allocations are
// counted by replacing the global operator new in this test program.

#include <time.h>
#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <numbers>
#include <random>
#include <stdexcept>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth_fcl/fcl_triangle_hierarchy.h"

namespace {
std::atomic<long> allocations{0};
}  // namespace

// Not inlined: GCC 12 would otherwise see free() on memory from operator new where a vector is
// freed, and warn (-Wmismatched-new-delete) although the pair is matched here.
[[gnu::noinline]] void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* pointer = std::malloc(size == 0 ? 1 : size))
    return pointer;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* pointer) noexcept {
  std::free(pointer);
}
[[gnu::noinline]] void operator delete(void* pointer, std::size_t) noexcept {
  std::free(pointer);
}

using namespace largesteps;
using cloth::ClothAsset;
using cloth::Index;
using cloth::ParticleVectors;
using cloth::TriangleMesh;
using cloth::Vector;
using cloth::Vector3;
using fcl_backend::FclTriangleHierarchy;
using Pairs = std::vector<std::pair<Index, Index>>;

namespace {

const double contactMargin = 0.004;  // m, the margin the timings are asked for

TriangleMesh sheetMesh(int resolution) {
  return cloth::makeGridSheet(resolution, 1.0, 1.0, Vector3::Zero(), Vector3::UnitY());
}

Vector flatten(const ParticleVectors& points) {
  Vector flat(3 * static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    cloth::particle(flat, static_cast<Index>(i)) = points[i];
  }
  return flat;
}

ParticleVectors crumpled(ParticleVectors points, double amplitude, unsigned seed) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<double> offset(-amplitude, amplitude);
  for (Vector3& point : points) {
    for (int axis = 0; axis < 3; ++axis)
      point[axis] += offset(generator);
  }
  return points;
}

// The sheet (in the z = 0 plane) folded over a line x = 0.5 around a half cylinder of `radius`,
// so the half beyond the fold lies back over the first, 2 x radius above it.
ParticleVectors folded(ParticleVectors points, double radius) {
  const double fold = 0.5;
  const double arc = std::numbers::pi * radius;
  for (Vector3& point : points) {
    const double s = point.x();
    if (s <= fold)
      continue;
    if (s < fold + arc) {
      const double angle = (s - fold) / radius;
      point.x() = fold + radius * std::sin(angle);
      point.z() = radius * (1.0 - std::cos(angle));
    } else {
      point.x() = fold - (s - fold - arc);
      point.z() = 2.0 * radius;
    }
  }
  return points;
}

// A rigid motion far from the rest pose: a quarter turn about a tilted axis and a shift.
ParticleVectors turned(ParticleVectors points) {
  const Eigen::AngleAxisd rotation(std::numbers::pi / 2.0, Vector3(1.0, 2.0, 3.0).normalized());
  for (Vector3& point : points)
    point = rotation * point + Vector3(3.0, -2.0, 1.0);
  return points;
}

// Two sheets in one mesh: `second` placed by its origin and v axis.
TriangleMesh twoPieces(int resolution, const Vector3& origin, const Vector3& vAxis) {
  TriangleMesh mesh = sheetMesh(resolution);
  const TriangleMesh second = cloth::makeGridSheet(resolution, 0.6, 0.6, origin, vAxis);
  const Index offset = static_cast<Index>(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), second.positions.begin(), second.positions.end());
  for (const auto& triangle : second.triangles) {
    mesh.triangles.push_back({triangle[0] + offset, triangle[1] + offset, triangle[2] + offset});
  }
  mesh.restCoordinates.insert(mesh.restCoordinates.end(), second.restCoordinates.begin(),
                              second.restCoordinates.end());
  return mesh;
}

// The same mesh with its initial pose (so its asset's rest positions) replaced.
TriangleMesh posed(TriangleMesh mesh, const ParticleVectors& pose) {
  mesh.positions = pose;
  return mesh;
}

struct Box {
  Vector3 lower;
  Vector3 upper;
};

// The box of a triangle's corners at start and at end, written independently of the hierarchy.
Box triangleBox(const ClothAsset& asset, Index triangle, const Vector& start, const Vector& end) {
  const auto& corners = asset.triangles()[static_cast<std::size_t>(triangle)].particles;
  Box box{cloth::particle(start, corners[0]), cloth::particle(start, corners[0])};
  for (const Index corner : corners) {
    for (const Vector* positions : {&start, &end}) {
      box.lower = box.lower.cwiseMin(cloth::particle(*positions, corner));
      box.upper = box.upper.cwiseMax(cloth::particle(*positions, corner));
    }
  }
  return box;
}

// Every pair a < b sharing no particle whose boxes, each grown by margin, overlap.
Pairs bruteForcePairs(const ClothAsset& asset, const Vector& start, const Vector& end,
                      double margin) {
  const Index count = static_cast<Index>(asset.triangles().size());
  std::vector<Box> boxes;
  for (Index t = 0; t < count; ++t)
    boxes.push_back(triangleBox(asset, t, start, end));
  Pairs pairs;
  for (Index a = 0; a < count; ++a) {
    const auto& cornersA = asset.triangles()[static_cast<std::size_t>(a)].particles;
    for (Index b = a + 1; b < count; ++b) {
      const auto& cornersB = asset.triangles()[static_cast<std::size_t>(b)].particles;
      bool shared = false;
      for (const Index p : cornersA) {
        shared = shared || std::find(cornersB.begin(), cornersB.end(), p) != cornersB.end();
      }
      if (shared)
        continue;
      const Box grownA{(boxes[a].lower.array() - margin).matrix(),
                       (boxes[a].upper.array() + margin).matrix()};
      const Box grownB{(boxes[b].lower.array() - margin).matrix(),
                       (boxes[b].upper.array() + margin).matrix()};
      const bool overlap = (grownA.lower.array() <= grownB.upper.array()).all() &&
                           (grownB.lower.array() <= grownA.upper.array()).all();
      if (overlap)
        pairs.emplace_back(a, b);
    }
  }
  return pairs;
}

Pairs bruteForcePairs(const ClothAsset& asset, const Vector& positions, double margin) {
  return bruteForcePairs(asset, positions, positions, margin);
}

// Each pair (a < b), and the pairs strictly ascending (so also without repeats).
bool strictlyAscending(const Pairs& pairs) {
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (pairs[k].first >= pairs[k].second)
      return false;
    if (k > 0 && !(pairs[k - 1] < pairs[k]))
      return false;
  }
  return true;
}

Pairs proximity(FclTriangleHierarchy& hierarchy, const Vector& positions, double margin) {
  Pairs pairs;
  hierarchy.proximityPairs(positions, margin, pairs);
  CHECK(strictlyAscending(pairs));
  return pairs;
}

Pairs swept(FclTriangleHierarchy& hierarchy, const Vector& start, const Vector& end,
            double margin) {
  Pairs pairs;
  hierarchy.sweptPairs(start, end, margin, pairs);
  CHECK(strictlyAscending(pairs));
  return pairs;
}

// Counts pairs whose triangles lie in different halves of the folded sheet (x of the rest
// centroid on either side of the fold), the pairs the fold creates.
long pairsAcrossFold(const ClothAsset& asset, const Pairs& pairs) {
  auto beyondFold = [&](Index triangle) {
    double x = 0.0;
    for (const Index corner : asset.triangles()[static_cast<std::size_t>(triangle)].particles) {
      x += asset.restPositions()[static_cast<std::size_t>(corner)].x();
    }
    return x / 3.0 > 0.5;
  };
  return std::count_if(pairs.begin(), pairs.end(), [&](const auto& pair) {
    return beyondFold(pair.first) != beyondFold(pair.second);
  });
}

}  // namespace

TEST_CASE("the tree has one leaf per triangle and refuses bad input", "[triangle_hierarchy]") {
  const auto asset = ClothAsset::fromMesh(sheetMesh(9));
  FclTriangleHierarchy hierarchy(*asset);
  CHECK(hierarchy.triangleCount() == static_cast<Index>(asset->triangles().size()));
  CHECK(hierarchy.nodeCount() == 2 * hierarchy.triangleCount() - 1);
  const Vector rest = flatten(asset->restPositions());
  Pairs pairs;
  CHECK_THROWS_AS(hierarchy.proximityPairs(rest.head(rest.size() - 3), contactMargin, pairs),
                  std::invalid_argument);
  CHECK_THROWS_AS(hierarchy.proximityPairs(rest, -1e-3, pairs), std::invalid_argument);
  CHECK_THROWS_AS(hierarchy.sweptPairs(rest, rest.head(rest.size() - 3), contactMargin, pairs),
                  std::invalid_argument);
  // The hierarchy still answers after refusing.
  CHECK(proximity(hierarchy, rest, contactMargin) == bruteForcePairs(*asset, rest, contactMargin));
}

TEST_CASE("a one-triangle mesh has no pairs and two loose triangles pair when close",
          "[triangle_hierarchy]") {
  TriangleMesh mesh;
  mesh.positions = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0)};
  mesh.triangles = {{0, 1, 2}};
  mesh.restCoordinates = {{cloth::Vector2(0, 0), cloth::Vector2(1, 0), cloth::Vector2(0, 1)}};
  const auto single = ClothAsset::fromMesh(mesh);
  FclTriangleHierarchy lone(*single);
  const Vector positions = flatten(single->restPositions());
  CHECK(proximity(lone, positions, 1.0).empty());
  CHECK(swept(lone, positions, positions, 1.0).empty());

  // A second triangle 1 cm above the first: paired from a margin of 5 mm (each box grown by
  // it) on.
  for (const Vector3& corner : {Vector3(0, 0, 0.01), Vector3(1, 0, 0.01), Vector3(0, 1, 0.01)}) {
    mesh.positions.push_back(corner);
  }
  mesh.triangles.push_back({3, 4, 5});
  mesh.restCoordinates.push_back(mesh.restCoordinates.front());
  const auto two = ClothAsset::fromMesh(mesh);
  FclTriangleHierarchy pair(*two);
  const Vector both = flatten(two->restPositions());
  CHECK(proximity(pair, both, 0.0049).empty());
  CHECK(proximity(pair, both, 0.0051) == Pairs{{0, 1}});
}

TEST_CASE("proximity pairs on a flat sheet are the brute-force pairs", "[triangle_hierarchy]") {
  // Margin 0 makes boxes of neighbouring cells touch exactly: touching counts as overlap.
  const int resolution = GENERATE(2, 3, 8, 17);
  const double margin = GENERATE(as<double>{}, 0.0, contactMargin, 0.05);
  CAPTURE(resolution, margin);
  const auto asset = ClothAsset::fromMesh(sheetMesh(resolution));
  FclTriangleHierarchy hierarchy(*asset);
  const Vector rest = flatten(asset->restPositions());
  const Pairs expected = bruteForcePairs(*asset, rest, margin);
  CHECK(proximity(hierarchy, rest, margin) == expected);
  if (resolution >= 8)
    CHECK(!expected.empty());
}

TEST_CASE("proximity pairs on a crumpled sheet are the brute-force pairs", "[triangle_hierarchy]") {
  const int resolution = 20;
  const double cell = 1.0 / (resolution - 1);
  const double amplitude = GENERATE_COPY(0.3 * cell, 3.0 * cell);
  // as<double> because Catch2 v2 takes the generated type from the first value, and a named
  // constant there makes it a reference to the temporaries after it.
  const double margin = GENERATE(as<double>{}, contactMargin, 0.02);
  CAPTURE(amplitude, margin);
  const auto asset = ClothAsset::fromMesh(sheetMesh(resolution));
  FclTriangleHierarchy hierarchy(*asset);
  const Vector positions = flatten(crumpled(asset->restPositions(), amplitude, 7u));
  const Pairs expected = bruteForcePairs(*asset, positions, margin);
  CHECK(!expected.empty());
  CHECK(proximity(hierarchy, positions, margin) == expected);
}

TEST_CASE("proximity pairs on a sheet folded onto itself are the brute-force pairs",
          "[triangle_hierarchy]") {
  const auto asset = ClothAsset::fromMesh(sheetMesh(24));
  FclTriangleHierarchy hierarchy(*asset);
  // Layers 4 mm apart, closer than twice the margin: the fold brings most triangles of one half
  // against the other.
  const Vector positions = flatten(folded(asset->restPositions(), 0.002));
  const Pairs pairs = proximity(hierarchy, positions, contactMargin);
  CHECK(pairs == bruteForcePairs(*asset, positions, contactMargin));
  CHECK(pairsAcrossFold(*asset, pairs) > static_cast<long>(asset->triangles().size()) / 2);
}

TEST_CASE("proximity pairs on a mesh of two pieces are the brute-force pairs",
          "[triangle_hierarchy]") {
  // A smaller sheet lying 2 mm over the first, and one standing across it (the two pieces
  // pass through each other along a line).
  const bool standing = GENERATE(false, true);
  CAPTURE(standing);
  const TriangleMesh mesh = standing ? twoPieces(16, Vector3(0.2, 0.5, -0.3), Vector3::UnitZ())
                                     : twoPieces(16, Vector3(0.3, 0.2, 0.002), Vector3::UnitY());
  const auto asset = ClothAsset::fromMesh(mesh);
  FclTriangleHierarchy hierarchy(*asset);
  const Vector positions = flatten(asset->restPositions());
  const Pairs pairs = proximity(hierarchy, positions, contactMargin);
  CHECK(pairs == bruteForcePairs(*asset, positions, contactMargin));
  // Pairs between the pieces exist: the second piece's triangles come after the first's.
  const Index firstPiece = 2 * 15 * 15;
  CHECK(std::any_of(pairs.begin(), pairs.end(), [&](const auto& pair) {
    return pair.first < firstPiece && pair.second >= firstPiece;
  }));
}

TEST_CASE("a tree built flat and refitted through large motion gives a fresh tree's pairs",
          "[triangle_hierarchy]") {
  const TriangleMesh mesh = sheetMesh(20);
  const auto asset = ClothAsset::fromMesh(mesh);
  FclTriangleHierarchy hierarchy(*asset);
  const ParticleVectors& rest = asset->restPositions();
  // Each pose after one far from it: the boxes of a query must not remember the last query.
  const std::vector<ParticleVectors> poses = {folded(rest, 0.002), crumpled(rest, 0.2, 11u),
                                              turned(folded(rest, 0.01)), rest,
                                              folded(rest, 0.002)};
  for (std::size_t k = 0; k < poses.size(); ++k) {
    CAPTURE(k);
    const Vector positions = flatten(poses[k]);
    const Pairs expected = bruteForcePairs(*asset, positions, contactMargin);
    const Pairs refitted = proximity(hierarchy, positions, contactMargin);
    CHECK(refitted == expected);
    const auto freshAsset = ClothAsset::fromMesh(posed(mesh, poses[k]));
    FclTriangleHierarchy fresh(*freshAsset);
    CHECK(proximity(fresh, positions, contactMargin) == refitted);
  }
}

TEST_CASE("swept pairs are the pairs whose swept boxes overlap", "[triangle_hierarchy]") {
  const TriangleMesh mesh = sheetMesh(20);
  const auto asset = ClothAsset::fromMesh(mesh);
  FclTriangleHierarchy hierarchy(*asset);
  const ParticleVectors& rest = asset->restPositions();
  const double cell = 1.0 / 19.0;
  struct Motion {
    ParticleVectors start;
    ParticleVectors end;
  };
  // A small step of a crumpled sheet, the fold closing from 6 cm to 4 mm, and a large jump.
  const std::vector<Motion> motions = {
      {crumpled(rest, cell, 3u), crumpled(crumpled(rest, cell, 3u), 0.1 * cell, 4u)},
      {folded(rest, 0.03), folded(rest, 0.002)},
      {rest, turned(crumpled(rest, 0.1, 5u))}};
  for (std::size_t k = 0; k < motions.size(); ++k) {
    CAPTURE(k);
    const Vector start = flatten(motions[k].start);
    const Vector end = flatten(motions[k].end);
    const Pairs pairs = swept(hierarchy, start, end, contactMargin);
    CHECK(pairs == bruteForcePairs(*asset, start, end, contactMargin));
    // Swept boxes enclose both poses, so the pairs of either pose are among them.
    for (const Vector* pose : {&start, &end}) {
      const Pairs still = proximity(hierarchy, *pose, contactMargin);
      CHECK(std::includes(pairs.begin(), pairs.end(), still.begin(), still.end()));
    }
    // With no motion the swept pairs are the proximity pairs.
    CHECK(swept(hierarchy, end, end, contactMargin) == proximity(hierarchy, end, contactMargin));
  }
}

TEST_CASE("queries allocate nothing once their buffers have grown", "[triangle_hierarchy]") {
  const auto asset = ClothAsset::fromMesh(sheetMesh(32));
  FclTriangleHierarchy hierarchy(*asset);
  const Vector flat = flatten(asset->restPositions());
  const Vector fold = flatten(folded(asset->restPositions(), 0.002));
  Pairs proximityBuffer;
  Pairs sweptBuffer;
  hierarchy.proximityPairs(fold, contactMargin, proximityBuffer);
  hierarchy.sweptPairs(flat, fold, contactMargin, sweptBuffer);
  const long before = allocations.load();
  for (int round = 0; round < 3; ++round) {
    hierarchy.proximityPairs(flat, contactMargin, proximityBuffer);
    hierarchy.proximityPairs(fold, contactMargin, proximityBuffer);
    hierarchy.sweptPairs(flat, fold, contactMargin, sweptBuffer);
  }
  const long during = allocations.load() - before;
  CHECK(during == 0);
  CHECK(!proximityBuffer.empty());
  // The counter works: an allocation is seen.
  const long beforeProbe = allocations.load();
  auto* probe = new int(7);
  const long probed = allocations.load() - beforeProbe;
  delete probe;
  CHECK(probed == 1);
}

namespace {

// CPU time of the calling thread, ms: the machine is shared, so wall-clock time is printed too
// but is the less reliable of the two.
double threadMilliseconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return 1e3 * static_cast<double>(now.tv_sec) + 1e-6 * static_cast<double>(now.tv_nsec);
}

}  // namespace

// Cost for the lead, printed, not asserted: `triangle_hierarchy_test [.timing]`.
TEST_CASE("timing of the hierarchy's queries", "[.timing]") {
  using Clock = std::chrono::steady_clock;
  auto wallMilliseconds = [](Clock::time_point since) {
    return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
  };
  std::printf("1 m x 1 m sheet; ms per call, thread CPU time (wall clock in brackets)\n");
  std::printf("%-9s %-6s %6s %9s %7s %18s %8s %18s %8s\n", "particles", "pose", "margin",
              "triangles", "build", "proximityPairs", "pairs", "sweptPairs", "pairs");
  for (const int resolution : {32, 64, 128}) {
    const auto asset = ClothAsset::fromMesh(sheetMesh(resolution));
    const double cell = 1.0 / (resolution - 1);
    for (const bool fold : {false, true}) {
      for (const double margin : {contactMargin, 0.5 * contactMargin}) {
        const double buildStart = threadMilliseconds();
        FclTriangleHierarchy hierarchy(*asset);
        const double buildTime = threadMilliseconds() - buildStart;
        const ParticleVectors pose =
            fold ? folded(asset->restPositions(), 0.002) : asset->restPositions();
        const Vector positions = flatten(pose);
        // A step's motion: every particle moved by up to a tenth of a cell.
        const Vector moved = flatten(crumpled(pose, 0.1 * cell, 1u));
        Pairs pairs;
        Pairs sweptPairs;
        hierarchy.proximityPairs(positions, margin, pairs);
        hierarchy.sweptPairs(positions, moved, margin, sweptPairs);
        const int repeats = std::max(10, 400000 / static_cast<int>(asset->triangles().size()));
        double cpuStart = threadMilliseconds();
        Clock::time_point wallStart = Clock::now();
        for (int k = 0; k < repeats; ++k)
          hierarchy.proximityPairs(positions, margin, pairs);
        const double proximityCpu = (threadMilliseconds() - cpuStart) / repeats;
        const double proximityWall = wallMilliseconds(wallStart) / repeats;
        cpuStart = threadMilliseconds();
        wallStart = Clock::now();
        for (int k = 0; k < repeats; ++k) {
          hierarchy.sweptPairs(positions, moved, margin, sweptPairs);
        }
        const double sweptCpu = (threadMilliseconds() - cpuStart) / repeats;
        const double sweptWall = wallMilliseconds(wallStart) / repeats;
        std::printf("%4dx%-4d %-6s %4.0fmm %9zu %7.2f %8.3f (%7.3f) %8zu %8.3f (%7.3f) %8zu\n",
                    resolution, resolution, fold ? "folded" : "flat", 1e3 * margin,
                    asset->triangles().size(), buildTime, proximityCpu, proximityWall, pairs.size(),
                    sweptCpu, sweptWall, sweptPairs.size());
      }
    }
  }
}
