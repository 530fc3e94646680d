// Checks of the matrices and the reference path (../shared/docs/method.md sections 2, 4 and 7):
// the block sparse product, the filters and targets of the three constraint kinds, the reference
// direct solve of the prefiltered system (S A S + I - S) y = S (b - A z), dv = y + z, from
// largesteps/cloth/reference_solver.h against a dense solve built from toDense() and a dense
// filter, and the symmetric upper-block copy of A that the PCG multiplies with against the full
// matrix, extra (contact-like) blocks included. Shared helpers: solver_test_support.h.

#include <algorithm>
#include <tuple>

#include <Eigen/Cholesky>

#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/force_model.h"
#include "largesteps/cloth/reference_solver.h"
#include "largesteps/cloth/symmetric_block_matrix.h"
#include "solver_test_support.h"

using namespace largesteps::cloth;
using largesteps::testing::ConstrainedSystem;
using largesteps::testing::constraintViolation;
using largesteps::testing::kStepSize;
using largesteps::testing::makeConstrainedSystem;
using largesteps::testing::relativeDifference;
using largesteps::testing::uniformVector;

namespace {

// S as a dense matrix, built here independently of the library's filterMatrix: I for free
// particles, S_i for the constrained ones.
Eigen::MatrixXd denseFilter(const ParticleFilter& filter, Eigen::Index size) {
  Eigen::MatrixXd filterDense = Eigen::MatrixXd::Identity(size, size);
  for (std::size_t k = 0; k < filter.particles.size(); ++k) {
    filterDense.block<3, 3>(3 * filter.particles[k], 3 * filter.particles[k]) = filter.filters[k];
  }
  return filterDense;
}

}  // namespace

TEST_CASE("block sparse product and dense copy hold exactly the blocks put in",
          "[solver][matrix]") {
  std::mt19937 generator(1);
  const auto asset =
      ClothAsset::fromMesh(makeGridSheet(4, 1.0, 1.0, Vector3::Zero(), Vector3::UnitY()));
  const Index n = asset->particleCount();
  BlockSparseMatrix matrix(asset->pattern());
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  const BlockSparsityPattern& pattern = matrix.pattern();
  for (Index row = 0; row < n; ++row) {
    for (Index slot = pattern.rowStart[row]; slot < pattern.rowStart[row + 1]; ++slot) {
      const Matrix3 value =
          Eigen::Map<const Matrix3>(uniformVector(generator, 9, -1.0, 1.0).data());
      matrix.block(slot) = value;
      expected.block<3, 3>(3 * row, 3 * pattern.columns[slot]) += value;
    }
  }
  // Opposite corners share no element (outside the pattern); one of them twice, to accumulate.
  // (0, 1) shares an edge: an extra block inside the pattern is added to the stored block.
  REQUIRE(pattern.findSlot(0, n - 1) == -1);
  REQUIRE(pattern.findSlot(3, n - 4) == -1);
  REQUIRE(pattern.findSlot(0, 1) >= 0);
  const std::tuple<Index, Index, int> extras[] = {
      {0, n - 1, 1}, {n - 1, 0, 1}, {3, n - 4, 2}, {0, 1, 1}};
  for (const auto& [row, column, times] : extras) {
    for (int repeat = 0; repeat < times; ++repeat) {
      const Matrix3 value =
          Eigen::Map<const Matrix3>(uniformVector(generator, 9, -1.0, 1.0).data());
      matrix.addExtraBlock(row, column, value);
      expected.block<3, 3>(3 * row, 3 * column) += value;
    }
  }
  CHECK(matrix.extraBlocks().size() == 4);  // (0, 1) went into the pattern
  CHECK(relativeDifference(matrix.toDense(), expected) < 1e-15);
  CHECK(relativeDifference(Eigen::MatrixXd(toEigenSparse(matrix)), expected) < 1e-15);
  CHECK(relativeDifference(matrix.blockAt(3, n - 4), expected.block<3, 3>(3 * 3, 3 * (n - 4))) <
        1e-15);
  for (int trial = 0; trial < 3; ++trial) {
    const Vector vector = uniformVector(generator, 3 * n, -1.0, 1.0);
    Vector product = Vector::Constant(3 * n, 1e30);  // stale contents must be overwritten
    matrix.multiply(vector, product);
    CHECK(relativeDifference(product, expected * vector) < 1e-14);
    CHECK(relativeDifference(product, matrix.toDense() * vector) < 1e-14);
  }
  // A vector zero but on a few particles, two of them ends of extra blocks (0 and n - 1),
  // multiplied by their columns alone.
  {
    const std::vector<Index> support = {0, 5, n - 1};
    Vector vector = Vector::Zero(3 * n);
    for (const Index j : support)
      vector.segment<3>(3 * j) = uniformVector(generator, 3, -1.0, 1.0);
    Vector product = Vector::Constant(3 * n, 1e30);
    std::vector<char> scratch;
    matrix.multiplySupported(vector, support, scratch, product);
    CHECK(relativeDifference(product, expected * vector) < 1e-14);
  }
  // Merging sums the repeated (3, n - 4) into one block and sorts by row; the matrix is the same.
  matrix.mergeExtraBlocks();
  REQUIRE(matrix.extraBlocks().size() == 3);
  for (std::size_t k = 1; k < matrix.extraBlocks().size(); ++k) {
    const auto& before = matrix.extraBlocks()[k - 1];
    const auto& after = matrix.extraBlocks()[k];
    CHECK(std::make_pair(before.row, before.column) < std::make_pair(after.row, after.column));
  }
  CHECK(relativeDifference(matrix.toDense(), expected) < 1e-15);
  const Vector vector = uniformVector(generator, 3 * n, -1.0, 1.0);
  Vector product(3 * n);
  matrix.multiply(vector, product);
  CHECK(relativeDifference(product, expected * vector) < 1e-14);
  matrix.setZero();
  CHECK(matrix.extraBlocks().empty());
  CHECK(matrix.toDense().isZero(0.0));
}

TEST_CASE("buildFilter gives each constraint kind its filter and target", "[solver][constraints]") {
  const ConstrainedSystem system = makeConstrainedSystem(2);
  REQUIRE(system.filter.particles == std::vector<Index>{0, 5, 30, 35});
  const Vector& positions = system.positions;
  const Vector& velocities = system.velocities;
  for (const ParticleConstraint& constraint : system.constraints) {
    const auto found = std::find(system.filter.particles.begin(), system.filter.particles.end(),
                                 constraint.particle);
    const Matrix3& filter = system.filter.filters[found - system.filter.particles.begin()];
    const Vector3 axis = constraint.axis;
    Matrix3 expected = Matrix3::Zero();  // pin: nothing free
    if (constraint.kind == ConstraintKind::Line)
      expected = axis * axis.transpose();
    if (constraint.kind == ConstraintKind::Plane)
      expected = Matrix3::Identity() - axis * axis.transpose();
    INFO("particle " << constraint.particle);
    CHECK((filter - expected).norm() < 1e-15);
    const Vector3 position = particle(positions, constraint.particle);
    const Vector3 wanted =
        (constraint.anchor + kStepSize * constraint.anchorVelocity - position) / kStepSize -
        Vector3(particle(velocities, constraint.particle));
    CHECK((Vector3(particle(system.target, constraint.particle)) -
           (Matrix3::Identity() - expected) * wanted)
              .norm() < 1e-12 * wanted.norm());
  }
  // Free particles have no target.
  double freeTarget = 0.0;
  for (Index i = 0; i < system.asset->particleCount(); ++i) {
    if (std::find(system.filter.particles.begin(), system.filter.particles.end(), i) ==
        system.filter.particles.end())
      freeTarget = std::max(freeTarget, particle(system.target, i).norm());
  }
  CHECK(freeTarget == 0.0);
}

TEST_CASE("the reference direct solve matches a dense solve of the prefiltered system",
          "[solver][reference]") {
  ConstrainedSystem system = makeConstrainedSystem(10);
  const Index n = system.asset->particleCount();
  const Eigen::Index size = system.size();
  // A spring between two free particles that share no element, so that A has extra blocks
  // (one of them added in two halves, to accumulate) and stays symmetric positive definite.
  const Index first = 1, second = n - 2;
  REQUIRE(system.matrix.pattern().findSlot(first, second) == -1);
  const Matrix3 spring = 0.5 * system.matrix.blockAt(first, first).norm() * Matrix3::Identity();
  system.matrix.addExtraBlock(first, first, spring);
  system.matrix.addExtraBlock(second, second, spring);
  system.matrix.addExtraBlock(first, second, -0.5 * spring);
  system.matrix.addExtraBlock(first, second, -0.5 * spring);
  system.matrix.addExtraBlock(second, first, -spring);
  REQUIRE(system.matrix.extraBlocks().size() == 3);  // the diagonal ones went into the pattern

  const Eigen::MatrixXd matrix = system.matrix.toDense();
  REQUIRE(relativeDifference(matrix, matrix.transpose()) < 1e-15);
  CHECK(relativeDifference(Eigen::MatrixXd(toEigenSparse(system.matrix)), matrix) < 1e-15);
  const Eigen::MatrixXd filter = denseFilter(system.filter, size);
  CHECK(relativeDifference(Eigen::MatrixXd(filterMatrix(system.filter, n)), filter) == 0.0);

  // The dense prefiltered system and its LDL^T solve.
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(size, size);
  const Eigen::MatrixXd left = filter * matrix * filter + identity - filter;
  const Vector right = filter * (system.rightHandSide - matrix * system.target);
  const PrefilteredSystem prefiltered =
      prefilteredSystem(system.matrix, system.rightHandSide, system.filter, system.target);
  CHECK(relativeDifference(Eigen::MatrixXd(prefiltered.matrix), left) < 1e-14);
  CHECK(relativeDifference(prefiltered.rightHandSide, right) < 1e-14);
  const Eigen::LDLT<Eigen::MatrixXd> factorization(left);
  REQUIRE(factorization.info() == Eigen::Success);
  REQUIRE(factorization.isPositive());
  const Vector expected = factorization.solve(right) + system.target;

  const ReferenceSolveResult direct =
      solveDirect(system.matrix, system.rightHandSide, system.filter, system.target);
  REQUIRE(direct.succeeded);
  const double error = (direct.velocityChange - expected).norm() / expected.norm();
  CAPTURE(error, direct.relativeResidual);
  CHECK(direct.iterations == 0);
  CHECK(error < 1e-10);
  CHECK(direct.relativeResidual < 1e-10);
  CHECK(constraintViolation(system, direct.velocityChange) < 1e-12 * expected.norm());

  // filteredRelativeResidual against the dense formula |S (b - A dv)| / |S (b - A z)|.
  std::mt19937 generator(10);
  const Vector velocityChange = uniformVector(generator, size, -1.0, 1.0);
  const double denseResidual = (filter * (system.rightHandSide - matrix * velocityChange)).norm() /
                               (filter * (system.rightHandSide - matrix * system.target)).norm();
  CHECK(std::abs(filteredRelativeResidual(system.matrix, system.rightHandSide, system.filter,
                                          system.target, velocityChange) -
                 denseResidual) < 1e-12 * denseResidual);
  CHECK(filteredRelativeResidual(system.matrix, system.rightHandSide, system.filter, system.target,
                                 system.target) == Approx(1.0).epsilon(1e-14));
}

TEST_CASE("the symmetric upper-block copy multiplies as the full matrix, extra blocks included",
          "[solver][matrix]") {
  std::mt19937 generator(16);
  ConstrainedSystem system = makeConstrainedSystem(16);
  BlockSparseMatrix& matrix = system.matrix;
  const Index n = system.asset->particleCount();
  const Eigen::Index size = system.size();
  const double blockScale = matrix.blockAt(0, 0).norm();
  auto randomBlock = [&] {
    return Matrix3(
        blockScale * Eigen::Map<const Matrix3>(uniformVector(generator, 9, -1.0, 1.0).data()));
  };
  // Symmetric pairs (i, j) and (j, i) = value^T: two outside the pattern (one of them added
  // twice, to accumulate), one inside it; and a symmetric block on the diagonal.
  REQUIRE(matrix.pattern().findSlot(2, n - 3) == -1);
  REQUIRE(matrix.pattern().findSlot(n - 6, 4) == -1);
  REQUIRE(matrix.pattern().findSlot(7, 8) >= 0);
  const std::tuple<Index, Index, int> pairs[] = {{2, n - 3, 2}, {n - 6, 4, 1}, {7, 8, 1}};
  for (const auto& [row, column, times] : pairs) {
    for (int repeat = 0; repeat < times; ++repeat) {
      const Matrix3 value = randomBlock();
      matrix.addExtraBlock(row, column, value);
      matrix.addExtraBlock(column, row, value.transpose());
    }
  }
  const Matrix3 diagonalExtra = randomBlock();
  matrix.addExtraBlock(10, 10, diagonalExtra + diagonalExtra.transpose());
  REQUIRE(matrix.extraBlocks().size() == 6);  // (7, 8), (8, 7) and (10, 10) are in the pattern
  const Eigen::MatrixXd dense = matrix.toDense();
  REQUIRE(relativeDifference(dense, dense.transpose()) < 1e-15);

  SymmetricBlockMatrix symmetric;
  symmetric.assign(matrix);
  REQUIRE(symmetric.rows() == n);
  double worstDiagonal = 0.0;
  for (Index i = 0; i < n; ++i) {
    worstDiagonal = std::max(worstDiagonal, relativeDifference(Matrix3(symmetric.diagonalBlock(i)),
                                                               matrix.blockAt(i, i)));
  }
  CHECK(worstDiagonal < 1e-15);
  for (int trial = 0; trial < 3; ++trial) {
    const Vector vector = uniformVector(generator, size, -1.0, 1.0);
    Vector expected(size);
    matrix.multiply(vector, expected);
    Vector product = Vector::Constant(size, 1e30);  // stale contents must be overwritten
    const double dot = symmetric.multiply(vector, product);
    const double productError = relativeDifference(product, expected);
    const double expectedDot = vector.dot(expected);
    const double dotError = std::abs(dot - expectedDot) / std::abs(expectedDot);
    CAPTURE(trial, productError, dot, expectedDot, dotError);
    CHECK(productError < 1e-14);
    CHECK(relativeDifference(product, dense * vector) < 1e-14);
    CHECK(dotError < 1e-14);
  }
  // Reassigned from a matrix without the extra blocks, nothing of them stays behind.
  const ConstrainedSystem plain = makeConstrainedSystem(16);
  symmetric.assign(plain.matrix);
  const Vector vector = uniformVector(generator, size, -1.0, 1.0);
  Vector expected(size), product(size);
  plain.matrix.multiply(vector, expected);
  symmetric.multiply(vector, product);
  CHECK(relativeDifference(product, expected) < 1e-14);
  CHECK(relativeDifference(product, dense * vector) > 1e-3);  // the extras did change A x
}
