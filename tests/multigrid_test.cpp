// Checks of the aggregation (aggregation.h) and of the multigrid cycle (multigrid_preconditioner.h)
// that preconditions the prefiltered PCG. The cycle must be a fixed symmetric positive definite
// linear operator, or plain PCG on it is not justified: checked on its dense matrix, built by
// applying it to every unit vector, with and without stiff contact-like blocks outside the
// pattern. And it must give the same bits on any number of threads (parallel.h).

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "finite_difference.h"
#include "largesteps/cloth/aggregation.h"
#include "largesteps/cloth/implicit_euler.h"
#include "largesteps/cloth/multigrid_preconditioner.h"
#include "largesteps/cloth/parallel.h"
#include "scene_test_support.h"
#include "solver_test_support.h"

using namespace largesteps::cloth;
using largesteps::testing::addContactSprings;
using largesteps::testing::ConstrainedSystem;
using largesteps::testing::makeConstrainedSystem;
using largesteps::testing::randomUnitVector;
using largesteps::testing::uniformVector;

namespace {

// Every row in exactly one aggregate of 1..4 members that are connected in the pattern.
void checkAggregation(const BlockSparsityPattern& pattern, const Aggregation& aggregation) {
  REQUIRE(aggregation.aggregateOf.size() == static_cast<std::size_t>(pattern.rows));
  REQUIRE(aggregation.memberStart.size() == static_cast<std::size_t>(aggregation.coarseCount) + 1);
  REQUIRE(aggregation.members.size() == static_cast<std::size_t>(pattern.rows));
  std::vector<int> seen(pattern.rows, 0);
  for (Index a = 0; a < aggregation.coarseCount; ++a) {
    const Index first = aggregation.memberStart[a], last = aggregation.memberStart[a + 1];
    const Index size = last - first;
    CAPTURE(a, size);
    CHECK(size >= 1);
    CHECK(size <= 4);
    for (Index m = first; m < last; ++m) {
      const Index row = aggregation.members[m];
      ++seen[row];
      CHECK(aggregation.aggregateOf[row] == a);
    }
    // Connected: a search from the first member through pattern entries between members
    // reaches them all.
    std::vector<Index> reached{aggregation.members[first]};
    for (std::size_t k = 0; k < reached.size(); ++k) {
      for (Index m = first; m < last; ++m) {
        const Index row = aggregation.members[m];
        if (std::find(reached.begin(), reached.end(), row) == reached.end() &&
            pattern.findSlot(reached[k], row) >= 0) {
          reached.push_back(row);
        }
      }
    }
    CHECK(static_cast<Index>(reached.size()) == size);
  }
  CHECK(std::all_of(seen.begin(), seen.end(), [](int count) { return count == 1; }));
}

// A flat irregular disc: a centre and rings of 7, 12, 19, 24 and 31 jittered particles, each
// ring zipped to the next by angle, so the valences vary and nothing is grid-like.
TriangleMesh makeIrregularDisc() {
  std::mt19937 generator(11);
  TriangleMesh mesh;
  mesh.positions.push_back(Vector3::Zero());
  std::vector<Index> ringStart{0};
  std::vector<double> angles{0.0};
  const std::vector<Index> counts{7, 12, 19, 24, 31};
  for (std::size_t ring = 0; ring < counts.size(); ++ring) {
    ringStart.push_back(static_cast<Index>(mesh.positions.size()));
    for (Index k = 0; k < counts[ring]; ++k) {
      const double angle = 2.0 * std::numbers::pi *
                           (k + largesteps::testing::uniform(generator, -0.2, 0.2)) / counts[ring];
      const double radius = 0.1 * (static_cast<double>(ring) + 1.0 +
                                   largesteps::testing::uniform(generator, -0.15, 0.15));
      angles.push_back(angle);
      mesh.positions.emplace_back(radius * std::cos(angle), radius * std::sin(angle), 0.0);
    }
  }
  auto addTriangle = [&](Index a, Index b, Index c) {
    const Vector2 pa = mesh.positions[a].head<2>(), pb = mesh.positions[b].head<2>(),
                  pc = mesh.positions[c].head<2>();
    const Vector2 e1 = pb - pa, e2 = pc - pa;
    if (e1.x() * e2.y() - e1.y() * e2.x() < 0.0)
      std::swap(b, c);  // counter-clockwise
    mesh.triangles.push_back({a, b, c});
    mesh.restCoordinates.push_back(
        {mesh.positions[a].head<2>(), mesh.positions[b].head<2>(), mesh.positions[c].head<2>()});
  };
  for (Index k = 0; k < counts[0]; ++k)
    addTriangle(0, 1 + k, 1 + (k + 1) % counts[0]);
  for (std::size_t ring = 1; ring < counts.size(); ++ring) {
    const Index innerStart = ringStart[ring], innerCount = counts[ring - 1];
    const Index outerStart = ringStart[ring + 1], outerCount = counts[ring];
    // Unwrapped angle of the k-th particle of a ring (k may reach the count: one turn on).
    auto angleOf = [&](Index start, Index count, Index k) {
      return angles[start + k % count] + 2.0 * std::numbers::pi * (k / count);
    };
    Index inner = 0, outer = 0;
    while (inner < innerCount || outer < outerCount) {
      const bool advanceInner =
          outer == outerCount ||
          (inner < innerCount &&
           angleOf(innerStart, innerCount, inner + 1) < angleOf(outerStart, outerCount, outer + 1));
      const Index a = innerStart + inner % innerCount, b = outerStart + outer % outerCount;
      if (advanceInner) {
        addTriangle(a, innerStart + (inner + 1) % innerCount, b);
        ++inner;
      } else {
        addTriangle(a, outerStart + (outer + 1) % outerCount, b);
        ++outer;
      }
    }
  }
  return mesh;
}

// The cycle's dense matrix: column k is apply(e_k).
Eigen::MatrixXd cycleMatrix(MultigridPreconditioner& multigrid, Eigen::Index size) {
  Eigen::MatrixXd dense(size, size);
  Vector unit = Vector::Zero(size), out(size);
  for (Eigen::Index k = 0; k < size; ++k) {
    unit(k) = 1.0;
    multigrid.apply(unit, out);
    dense.col(k) = out;
    unit(k) = 0.0;
  }
  return dense;
}

// Symmetric (to round-off), positive definite and linear, on random vectors and on its dense
// matrix, for A prefiltered by `filter`.
void checkSymmetricPositiveDefinite(const BlockSparseMatrix& matrix, const ParticleFilter& filter,
                                    unsigned seed, const MultigridSettings& settings = {}) {
  MultigridPreconditioner multigrid;
  multigrid.build(matrix.sharedPattern(), settings);
  REQUIRE(multigrid.levelCount() >= 2);  // a cycle with a coarse correction, not one solve
  REQUIRE(multigrid.update(matrix, filter, 1));
  const Eigen::Index size = 3 * matrix.rows();
  std::mt19937 generator(seed);
  for (int trial = 0; trial < 5; ++trial) {
    const Vector u = uniformVector(generator, size, -1.0, 1.0);
    const Vector v = uniformVector(generator, size, -1.0, 1.0);
    Vector cycleU(size), cycleV(size), cycleCombination(size);
    multigrid.apply(u, cycleU);
    multigrid.apply(v, cycleV);
    const double a = largesteps::testing::uniform(generator, -2.0, 2.0);
    const double b = largesteps::testing::uniform(generator, -2.0, 2.0);
    multigrid.apply(a * u + b * v, cycleCombination);
    const double asymmetry =
        std::abs(u.dot(cycleV) - v.dot(cycleU)) / std::sqrt(u.dot(cycleU) * v.dot(cycleV));
    const double nonlinearity =
        (cycleCombination - a * cycleU - b * cycleV).norm() / cycleCombination.norm();
    CAPTURE(settings.coarseVisits, trial, multigrid.levelCount(), asymmetry, nonlinearity,
            u.dot(cycleU));
    CHECK(asymmetry < 1e-10);
    // Round-off: a free sheet's cycle amplifies its smoothest mode by about 1e4 over the rest.
    CHECK(nonlinearity < 1e-10);
    if (trial == 0)
      WARN("coarseVisits " << settings.coarseVisits << ", " << multigrid.levelCount()
                           << " levels: |u.Bv - v.Bu| / sqrt(u.Bu v.Bv) = " << asymmetry);
    CHECK(u.dot(cycleU) > 0.0);
  }
  const Eigen::MatrixXd dense = cycleMatrix(multigrid, size);
  const double asymmetry =
      (dense - dense.transpose()).cwiseAbs().maxCoeff() / dense.cwiseAbs().maxCoeff();
  const double smallest =
      largesteps::testing::smallestEigenvalueRatio(0.5 * (dense + dense.transpose()));
  CAPTURE(settings.coarseVisits, multigrid.levelCount(), asymmetry, smallest);
  CHECK(asymmetry < 1e-10);
  CHECK(smallest > 1e-12);  // clear of round-off, which is ~1e-16 of the largest
}

// The last system of a hanging sheet at this resolution after a few frames.
struct SceneSystem {
  BlockSparseMatrix matrix;
  ParticleFilter filter;
};

SceneSystem sceneSystem(largesteps::engine::Scene (*build)(const largesteps::samples::SceneOptions&),
                        int resolution, int frames) {
  largesteps::samples::SceneOptions options;
  options.resolution = resolution;
  largesteps::engine::Scene scene = build(options);
  largesteps::testing::runFrames(scene, frames);
  const auto& integrator =
      dynamic_cast<const ImplicitEuler&>(largesteps::testing::firstCloth(scene).integrator());
  return {integrator.lastMatrix(), integrator.lastFilter()};
}

SceneSystem hangingSheetSystem(int resolution, int frames) {
  return sceneSystem(largesteps::samples::buildHangingSheet, resolution, frames);
}

}  // namespace

TEST_CASE("aggregation by matching makes connected aggregates of up to four on grids",
          "[multigrid][aggregation]") {
  for (const int resolution : {16, 32}) {
    const auto asset = ClothAsset::fromMesh(
        makeGridSheet(resolution, 1.0, 1.0, Vector3::Zero(), Vector3::UnitY()));
    const BlockSparsityPattern& pattern = *asset->pattern();
    const Aggregation aggregation = aggregateByMatching(pattern);
    CAPTURE(resolution, pattern.rows, aggregation.coarseCount);
    checkAggregation(pattern, aggregation);
    CHECK(5 * aggregation.coarseCount >= pattern.rows);
    CHECK(3 * aggregation.coarseCount <= pattern.rows);
  }
}

TEST_CASE("aggregation by matching makes connected aggregates of up to four on an irregular mesh",
          "[multigrid][aggregation]") {
  const TriangleMesh mesh = makeIrregularDisc();
  REQUIRE(validateMesh(mesh).empty());
  const auto asset = ClothAsset::fromMesh(mesh);
  const BlockSparsityPattern& pattern = *asset->pattern();
  const Aggregation aggregation = aggregateByMatching(pattern);
  CAPTURE(pattern.rows, mesh.triangles.size(), aggregation.coarseCount);
  checkAggregation(pattern, aggregation);
  CHECK(5 * aggregation.coarseCount >= pattern.rows);
  CHECK(3 * aggregation.coarseCount <= pattern.rows);
}

TEST_CASE("the multigrid cycle is a symmetric positive definite linear operator", "[multigrid]") {
  SECTION("the 6x6 constrained system") {
    for (unsigned seed = 21; seed <= 23; ++seed) {
      const ConstrainedSystem system = makeConstrainedSystem(seed);
      checkSymmetricPositiveDefinite(system.matrix, system.filter, seed);
    }
  }
  SECTION("a 16x16 hanging sheet after 5 frames") {
    const SceneSystem system = hangingSheetSystem(16, 5);
    checkSymmetricPositiveDefinite(system.matrix, system.filter, 24);
  }
  SECTION("a 24x24 hanging sheet after 5 frames: a W-cycle above a V-cycle") {
    // Levels of 576, 144, 36 and 9 rows: the 144-row level is visited twice, the 36-row one
    // (fewer than revisitRows) once per visit, so both kinds of visit meet in one cycle.
    MultigridSettings settings;
    settings.revisitRows = 100;
    const SceneSystem system = hangingSheetSystem(24, 5);
    MultigridPreconditioner levels;
    levels.build(system.matrix.sharedPattern(), settings);
    REQUIRE(levels.levelCount() == 4);
    REQUIRE(levels.levelRows(1) >= settings.revisitRows);
    REQUIRE(levels.levelRows(2) < settings.revisitRows);
    checkSymmetricPositiveDefinite(system.matrix, system.filter, 29, settings);
  }
  SECTION("a free 32x32 sheet after a frame: nothing constrained, nothing filtered") {
    // A free sheet at rest has no constraint and no contact: the filter is empty and the
    // levels are the plain system. (A cycle that went indefinite here kept a falling sheet
    // in the air: its first preconditioned residual had r . B r < 0.)
    const SceneSystem system = sceneSystem(largesteps::samples::buildFreeFall, 32, 1);
    REQUIRE(system.filter.particles.empty());
    const Eigen::MatrixXd dense = system.matrix.toDense();
    CHECK(largesteps::testing::smallestEigenvalueRatio(dense) > 1e-12);
    checkSymmetricPositiveDefinite(system.matrix, system.filter, 31);
  }
  SECTION("a 16x16 hanging sheet after 5 frames, V-cycle") {
    // For contrast with the W-cycle above: with coarseVisits = 1 no coarse level is revisited,
    // so a fault in the revisit shows above and not here.
    MultigridSettings settings;
    settings.coarseVisits = 1;
    const SceneSystem system = hangingSheetSystem(16, 5);
    checkSymmetricPositiveDefinite(system.matrix, system.filter, 24, settings);
  }
}

TEST_CASE("the multigrid cycle stays symmetric positive definite with stiff off-pattern blocks",
          "[multigrid][matrix]") {
  for (const double stiffnessFactor : {10.0, 1000.0}) {
    CAPTURE(stiffnessFactor);
    SECTION("6x6 constrained system, factor " + std::to_string(static_cast<int>(stiffnessFactor))) {
      ConstrainedSystem system = makeConstrainedSystem(25);
      std::mt19937 generator(25);
      // The pinned corner 0 with 21, the plane particle 5 with the line particle 30, and more.
      addContactSprings(system.matrix, stiffnessFactor, {{0, 21}, {5, 30}}, 4, generator);
      REQUIRE(system.matrix.extraBlocks().size() == 12);
      checkSymmetricPositiveDefinite(system.matrix, system.filter, 25);
    }
    SECTION("16x16 hanging sheet, factor " + std::to_string(static_cast<int>(stiffnessFactor))) {
      SceneSystem system = hangingSheetSystem(16, 5);
      std::mt19937 generator(26);
      // Both pinned corners, 0 and 15, among the spring ends.
      addContactSprings(system.matrix, stiffnessFactor, {{0, 200}, {15, 215}}, 30, generator);
      REQUIRE(system.matrix.extraBlocks().size() == 64);
      checkSymmetricPositiveDefinite(system.matrix, system.filter, 26);
      MultigridSettings vCycle;  // as above: the V-cycle, which revisits no coarse level
      vCycle.coarseVisits = 1;
      checkSymmetricPositiveDefinite(system.matrix, system.filter, 26, vCycle);
    }
  }
}

TEST_CASE("the multigrid cycle gives the same bits on one thread and on two", "[multigrid]") {
  // 128x128: its colours hold more than kParallelThreshold rows each, so the Gauss-Seidel
  // sweeps take the parallel path as well, not only the residual and transfer loops.
  const auto asset =
      ClothAsset::fromMesh(makeGridSheet(128, 1.0, 1.0, Vector3::Zero(), Vector3::UnitY()));
  std::mt19937 generator(27);
  // Bit-identity needs no physical system, only a positive definite one of the pattern: a
  // graph Laplacian of random rank-one couplings on every pattern entry, plus a small mass.
  BlockSparseMatrix matrix(asset->pattern());
  largesteps::testing::fillRandomLaplacian(matrix, generator);
  REQUIRE(matrix.extraBlocks().empty());
  addContactSprings(matrix, 10.0, {}, 20, generator);
  ParticleFilter filter;
  filter.particles = {0, 127};
  filter.filters = {Matrix3::Zero(), Matrix3::Zero()};

  MultigridPreconditioner single, dual;
  single.build(matrix.sharedPattern(), MultigridSettings{});
  dual.build(matrix.sharedPattern(), MultigridSettings{});
  REQUIRE(single.update(matrix, filter, 1));
  REQUIRE(dual.update(matrix, filter, 2));
  // On average a colour of the finest level has more rows than the threshold, so some do.
  INFO("levels " << single.levelCount() << ", finest colours " << single.levelColours(0));
  REQUIRE(single.levelRows(0) / single.levelColours(0) >= kParallelThreshold);
  const Vector in = uniformVector(generator, 3 * matrix.rows(), -1.0, 1.0);
  Vector outSingle(in.size()), outDual(in.size());
  single.apply(in, outSingle);
  dual.apply(in, outDual);
  CHECK(outSingle.allFinite());
  CHECK(outSingle.norm() > 0.0);
  const Eigen::Index differing = (outSingle.array() != outDual.array()).count();
  CAPTURE(differing);
  CHECK(differing == 0);
}

TEST_CASE("the cycle's residual from its last sweep equals the direct residual", "[multigrid]") {
  // applyInOrder's residual, in - M cycle(in), is what the PCG takes M s from instead of a
  // product (prefiltered_pcg.cpp): from half a product with the last backward sweep's change,
  // or by a product when the finest level is solved directly.
  std::mt19937 generator(28);
  auto check = [&](const SceneSystem& system, const MultigridSettings& settings,
                   int expectedLevels) {
    MultigridPreconditioner multigrid;
    multigrid.build(system.matrix.sharedPattern(), settings);
    REQUIRE(multigrid.levelCount() == expectedLevels);
    REQUIRE(multigrid.update(system.matrix, system.filter, 1));
    const Vector in = uniformVector(generator, 3 * system.matrix.rows(), -1.0, 1.0);
    Vector out(in.size()), residual(in.size()), product(in.size());
    multigrid.applyInOrder(in, out, &residual);
    multigrid.multiplyFinest(out, product);
    const Vector direct = in - product;
    CAPTURE(multigrid.levelCount(), settings.coarsestRows, direct.norm() / in.norm());
    CHECK((residual - direct).norm() < 1e-12 * (in.norm() + product.norm()));
  };
  SceneSystem sheet = hangingSheetSystem(16, 5);
  addContactSprings(sheet.matrix, 1000.0, {{0, 200}, {15, 215}}, 30, generator);
  check(sheet, MultigridSettings{}, 3);
  MultigridSettings oneLevel;
  oneLevel.maxLevels = 1;
  check(sheet, oneLevel, 1);  // 256 rows: factored densely, the residual by a product
  // 1024 rows: too many to factor, the only level relaxed by a pair of sweeps.
  check(hangingSheetSystem(32, 2), oneLevel, 1);
}
