// Checks of the multigrid smoother's kernels (gauss_seidel.h) against the textbook block
// Gauss-Seidel sweep they replace, written here on dense matrices: the forward sweep from zero
// that reads only the blocks left of the diagonal, the full sweeps, the residuals computed
// from half a product after a sweep, and the product, with and without stiff blocks off the
// pattern. The kernels read the blocks two rows at a time (row_pairs.h), so these check that
// storage as well.

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/colour_order.h"
#include "largesteps/cloth/gauss_seidel.h"
#include "solver_test_support.h"

using namespace largesteps::cloth;
using largesteps::testing::addContactSprings;
using largesteps::testing::randomUnitVector;
using largesteps::testing::uniformVector;

namespace {

// A symmetric positive definite matrix on the pattern of a 16x16 sheet, stored in the order of
// its colouring as a multigrid level is: random rank-one couplings on every pattern entry (a
// graph Laplacian) plus a small mass; with `springFactor` > 0, contact-like springs off the
// pattern that much stiffer than the largest diagonal entry.
// The matrix, and the level that holds it (its blocks in pairs, row_pairs.h).
struct TestLevel {
  BlockSparseMatrix matrix;
  GaussSeidelLevel level;
};

TestLevel makeLevel(double springFactor, unsigned seed) {
  const auto asset =
      ClothAsset::fromMesh(makeGridSheet(16, 1.0, 1.0, Vector3::Zero(), Vector3::UnitY()));
  TestLevel test;
  GaussSeidelLevel& level = test.level;
  BlockSparseMatrix& matrix = test.matrix;
  std::vector<Index> positionOf, sourceSlot;
  const std::vector<Index> order = colourOrder(*asset->pattern(), level.colourStart);
  matrix = BlockSparseMatrix(std::make_shared<const BlockSparsityPattern>(
      renumber(*asset->pattern(), order, positionOf, sourceSlot)));
  std::mt19937 generator(seed);
  largesteps::testing::fillRandomLaplacian(matrix, generator);
  REQUIRE(matrix.extraBlocks().empty());
  if (springFactor > 0.0) {
    addContactSprings(matrix, springFactor, {}, 20, generator);
    matrix.mergeExtraBlocks();
    REQUIRE(!matrix.extraBlocks().empty());
  }
  level.pattern = matrix.sharedPattern();
  level.extraBlocks = matrix.extraBlocks();
  level.resize();
  level.pairs.fill(matrix.values(), nullptr, 1);
  std::vector<double> partials;
  REQUIRE(level.update(1, partials));
  return test;
}

// A matrix split into its pattern part and its extra blocks E, dense.
struct DenseParts {
  Eigen::MatrixXd pattern, extras;
};

DenseParts denseParts(const BlockSparseMatrix& matrix) {
  BlockSparseMatrix patternOnly = matrix;
  patternOnly.extraBlocks().clear();
  DenseParts parts{patternOnly.toDense(), {}};
  parts.extras = matrix.toDense() - parts.pattern;
  return parts;
}

// The textbook sweep: colour by colour, forward or in reverse, every row of the colour
// x_i += D'_i^-1 (b - E x_old - A x)_i on the whole dense row, D'_i = A_ii + shift_i I with
// shift_i the sum of the Frobenius norms of row i's extra blocks.
Vector referenceSweep(const GaussSeidelLevel& level, const DenseParts& parts, const Vector& b,
                      Vector x, bool forward) {
  const Index rows = level.rows();
  std::vector<double> shift(rows, 0.0);
  for (const BlockSparseMatrix::ExtraBlock& extra : level.extraBlocks)
    shift[extra.row] += extra.value.norm();
  const Vector extraProduct = parts.extras * x;
  const Index colours = static_cast<Index>(level.colourStart.size()) - 1;
  for (Index step = 0; step < colours; ++step) {
    const Index colour = forward ? step : colours - 1 - step;
    for (Index i = level.colourStart[colour]; i < level.colourStart[colour + 1]; ++i) {
      const Vector3 residual = b.segment<3>(3 * i) - extraProduct.segment<3>(3 * i) -
                               parts.pattern.middleRows<3>(3 * i) * x;
      const Matrix3 diagonal =
          parts.pattern.block<3, 3>(3 * i, 3 * i) + shift[i] * Matrix3::Identity();
      x.segment<3>(3 * i) += diagonal.inverse() * residual;
    }
  }
  return x;
}

double relativeDifference(const Vector& value, const Vector& expected) {
  return (value - expected).norm() / expected.norm();
}

}  // namespace

TEST_CASE("Gauss-Seidel kernels match the textbook sweep and residual",
          "[multigrid][gauss-seidel]") {
  for (const double springFactor : {0.0, 1000.0}) {
    CAPTURE(springFactor);
    TestLevel test = makeLevel(springFactor, 51);
    GaussSeidelLevel& level = test.level;
    const DenseParts parts = denseParts(test.matrix);
    const Eigen::MatrixXd matrix = parts.pattern + parts.extras;
    const Eigen::Index size = 3 * level.rows();
    REQUIRE(level.colourStart.size() > 3);  // several colours, so the order matters
    // Some colour of odd size ends in a pair of one row, and some pair's rows differ in length,
    // so the kernels' padding and single rows are exercised (row_pairs.h).
    const auto& pairs = level.pairs.pairs;
    CHECK(std::any_of(pairs.begin(), pairs.end(), [](const auto& pair) { return pair.rows == 1; }));
    CHECK(std::count(level.pairs.sourceSlots.begin(), level.pairs.sourceSlots.end(), -1) > 0);
    std::mt19937 generator(52);
    const Vector b = uniformVector(generator, size, -1.0, 1.0);

    // The product with the level's matrix, pattern and extra blocks.
    Vector product(size);
    multiply(level, b, product, 1);
    CHECK(relativeDifference(product, matrix * b) < 1e-14);

    // From zero: only the blocks left of the diagonal, against the full textbook sweep.
    Vector fromZero = uniformVector(generator, size, -1.0, 1.0);  // overwritten, never read
    forwardSweepFromZero(level, b, fromZero, 1);
    const Vector expectedFromZero = referenceSweep(level, parts, b, Vector::Zero(size), true);
    CHECK(relativeDifference(fromZero, expectedFromZero) < 1e-14);
    // And its residual, from the half product with the change (here x itself).
    Vector residual(size);
    residualAfterForwardSweep(level, fromZero, residual, 1);
    const Vector expectedResidual = b - matrix * fromZero;
    CAPTURE(expectedResidual.norm() / b.norm());
    CHECK((residual - expectedResidual).norm() < 1e-12 * b.norm());

    // From a nonzero x, both directions: the new x, its change, and the residual after it.
    for (const bool forward : {true, false}) {
      CAPTURE(forward);
      const Vector start = uniformVector(generator, size, -1.0, 1.0);
      Vector x = start, change(size);
      sweep(level, b, x, change, forward, 1);
      const Vector expected = referenceSweep(level, parts, b, start, forward);
      CHECK(relativeDifference(x, expected) < 1e-13);
      CHECK((change - (x - start)).norm() < 1e-14 * x.norm());
      if (forward) {
        residualAfterForwardSweep(level, change, residual, 1);
      } else {
        residualAfterBackwardSweep(level, change, residual, 1);
      }
      const Vector direct = b - matrix * x;
      CHECK((residual - direct).norm() < 1e-12 * (b.norm() + (matrix * x).norm()));
      // The residual must have shrunk, or the check above compared two wrong things.
      CHECK(direct.norm() < (b - matrix * start).norm());
    }
  }
}

TEST_CASE("Gauss-Seidel kernels give the same bits on one thread and on two",
          "[multigrid][gauss-seidel]") {
  // 16x16 colours hold fewer rows than kParallelThreshold, so this checks the row passes
  // (residuals) on two threads; multigrid_test.cpp covers the sweeps at 128x128.
  TestLevel test = makeLevel(10.0, 53);
  GaussSeidelLevel& level = test.level;
  std::mt19937 generator(54);
  const Eigen::Index size = 3 * level.rows();
  const Vector b = uniformVector(generator, size, -1.0, 1.0);
  Vector results[2];
  for (const int threads : {1, 2}) {
    Vector x(size), change(size), residual(size);
    forwardSweepFromZero(level, b, x, threads);
    residualAfterForwardSweep(level, x, residual, threads);
    sweep(level, b, x, change, false, threads);
    Vector after(size);
    residualAfterBackwardSweep(level, change, after, threads);
    results[threads - 1].resize(3 * size);
    results[threads - 1] << x, residual, after;
  }
  CHECK((results[0].array() != results[1].array()).count() == 0);
}
