// Checks of the linear algebra (../shared/docs/method.md sections 2, 4 and 7): the block sparse
// product, the filters and targets of the three constraint kinds, and the filtered PCG against
// two references on the prefiltered system (S A S + I - S) y = S (b - A z), dv = y + z:
// a direct sparse LDL^T solve and Eigen's conjugate gradient, both from
// largesteps/cloth/reference_solver.h. That reference path is itself checked here against a
// dense solve built from toDense() and a dense filter. Constraint exactness,
// (I - S_i) dv_i = z_i, must hold after every solve whatever the tolerance, iteration count and
// start (cold from z, or warm). The symmetric upper-block copy of A that the PCG multiplies with
// is checked against the full matrix, extra (contact-like) blocks included.

#include <algorithm>
#include <string>
#include <tuple>

#include <Eigen/Cholesky>

#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/filtered_pcg.h"
#include "largesteps/cloth/force_model.h"
#include "largesteps/cloth/reference_solver.h"
#include "largesteps/cloth/symmetric_block_matrix.h"

using namespace largesteps::cloth;
using largesteps::testing::randomUnitVector;
using largesteps::testing::relativeDifference;
using largesteps::testing::uniformVector;

namespace {

constexpr double kStepSize = 1.0 / 30.0;

// A, b of one backward-Euler step of a 6 x 6 sheet (1 m, calibrated material, projected
// stiffness) in a random perturbed, moving state under gravity, with a pin, a moving pin, a
// plane and a line constraint.
struct ConstrainedSystem {
  std::shared_ptr<const ClothAsset> asset;
  BlockSparseMatrix matrix;
  Vector rightHandSide;
  std::vector<ParticleConstraint> constraints;
  ParticleFilter filter;
  Vector target;                 // z
  Vector positions, velocities;  // the state A and b were built at

  Eigen::Index size() const { return 3 * asset->particleCount(); }
};

ConstrainedSystem makeConstrainedSystem(unsigned seed) {
  std::mt19937 generator(seed);
  const ClothMaterial material;
  ConstrainedSystem system;
  system.asset =
      ClothAsset::fromMesh(makeGridSheet(6, 1.0, 1.0, Vector3::Zero(), Vector3::UnitY()));
  const ClothAsset& asset = *system.asset;
  const Index n = asset.particleCount();
  ForceModel model = ForceModel::fromMaterial(material);
  model.hessianMode = HessianMode::PositiveSemidefinite;
  std::vector<double> masses;
  Vector positions(3 * n), gravity(3 * n);
  for (Index i = 0; i < n; ++i) {
    masses.push_back(material.density * asset.lumpedAreas()[i]);
    particle(positions, i) = asset.restPositions()[i];
    particle(gravity, i) = masses.back() * Vector3(0.0, 0.0, -9.81);
  }
  positions += uniformVector(generator, 3 * n, -0.02, 0.02);
  const Vector velocities = uniformVector(generator, 3 * n, -0.3, 0.3);

  const SystemCoefficients coefficients = SystemCoefficients::backwardEuler(kStepSize);
  ElementBuffers buffers;
  buffers.resize(asset);
  evaluateElements(asset, model, positions, velocities, kStepSize * velocities, coefficients,
                   buffers);
  system.matrix = BlockSparseMatrix(asset.pattern());
  assembleSystem(asset, buffers, coefficients, masses, gravity, &system.matrix,
                 system.rightHandSide);

  auto constraint = [&](Index p, ConstraintKind kind, const Vector3& axis, const Vector3& offset,
                        const Vector3& anchorVelocity) {
    return ParticleConstraint{p, kind, axis, Vector3(particle(positions, p)) + offset,
                              anchorVelocity};
  };
  // Listed out of particle order on purpose: buildFilter sorts them.
  system.constraints = {
      constraint(30, ConstraintKind::Line, randomUnitVector(generator),
                 uniformVector(generator, 3, -0.02, 0.02), Vector3::Zero()),
      constraint(0, ConstraintKind::Pin, Vector3::UnitZ(), Vector3(0.01, 0.0, 0.0),
                 Vector3(0.0, 0.0, 0.2)),
      constraint(5, ConstraintKind::Plane, randomUnitVector(generator),
                 uniformVector(generator, 3, -0.02, 0.02), Vector3(0.1, 0.0, 0.0)),
      constraint(35, ConstraintKind::Pin, Vector3::UnitZ(), Vector3::Zero(), Vector3::Zero())};
  REQUIRE(validateConstraints(system.constraints, n).empty());
  buildFilter(system.constraints, positions, velocities, kStepSize, system.filter, system.target);
  system.positions = positions;
  system.velocities = velocities;
  return system;
}

// S as a dense matrix, built here independently of the library's filterMatrix: I for free
// particles, S_i for the constrained ones.
Eigen::MatrixXd denseFilter(const ParticleFilter& filter, Eigen::Index size) {
  Eigen::MatrixXd filterDense = Eigen::MatrixXd::Identity(size, size);
  for (std::size_t k = 0; k < filter.particles.size(); ++k) {
    filterDense.block<3, 3>(3 * filter.particles[k], 3 * filter.particles[k]) = filter.filters[k];
  }
  return filterDense;
}

// dv from the library's direct solve of the prefiltered system, which must succeed.
Vector directSolve(const ConstrainedSystem& system, const Vector& rightHandSide) {
  const ReferenceSolveResult direct =
      solveDirect(system.matrix, rightHandSide, system.filter, system.target);
  REQUIRE(direct.succeeded);
  return direct.velocityChange;
}

// Largest |(I - S_i) dv_i - z_i| over the constrained particles.
double constraintViolation(const ConstrainedSystem& system, const Vector& velocityChange) {
  double worst = 0.0;
  for (std::size_t k = 0; k < system.filter.particles.size(); ++k) {
    const Index p = system.filter.particles[k];
    const Matrix3 constrained = Matrix3::Identity() - system.filter.filters[k];
    worst = std::max(
        worst, (constrained * particle(velocityChange, p) - particle(system.target, p)).norm());
  }
  return worst;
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

TEST_CASE("filtered PCG matches a direct solve of the prefiltered system", "[solver][pcg]") {
  for (unsigned seed = 3; seed <= 5; ++seed) {
    const ConstrainedSystem system = makeConstrainedSystem(seed);
    const Vector direct = directSolve(system, system.rightHandSide);
    REQUIRE(constraintViolation(system, direct) < 1e-12 * direct.norm());
    FilteredPcg solver;
    Vector velocityChange = Vector::Zero(system.size());
    const PcgResult result = solver.solve(system.matrix, system.rightHandSide, system.filter,
                                          system.target, {1e-10, 5000}, velocityChange);
    const double error = (velocityChange - direct).norm() / direct.norm();
    CAPTURE(seed, result.iterations, result.relativeResidual, error);
    CHECK(result.converged);
    CHECK(result.relativeResidual <= 1e-10);
    CHECK(error < 1e-7);
  }
}

TEST_CASE("filtered PCG holds the constraints exactly after every solve",
          "[solver][pcg][constraints]") {
  const ConstrainedSystem system = makeConstrainedSystem(6);
  std::mt19937 generator(6);
  for (const double tolerance : {1e-1, 1e-2, 1e-4}) {
    for (const int maxIterations : {1, 3, 10}) {
      // A warm start that violates the constraints: the solver must replace its constrained part.
      Vector velocityChange = uniformVector(generator, system.size(), -1.0, 1.0);
      FilteredPcg solver;
      const PcgResult result =
          solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                       {tolerance, maxIterations}, velocityChange);
      const double scale = std::max(velocityChange.lpNorm<Eigen::Infinity>(),
                                    system.target.lpNorm<Eigen::Infinity>());
      CAPTURE(tolerance, maxIterations, result.iterations, result.converged, scale);
      CHECK(result.iterations <= maxIterations);
      CHECK(constraintViolation(system, velocityChange) <= 1e-12 * scale);
    }
  }
}

TEST_CASE("filtered PCG reports an exhausted iteration limit, and stops at once on a zero system",
          "[solver][pcg]") {
  const ConstrainedSystem system = makeConstrainedSystem(7);
  FilteredPcg solver;
  Vector velocityChange = Vector::Zero(system.size());
  const PcgResult limited = solver.solve(system.matrix, system.rightHandSide, system.filter,
                                         system.target, {1e-10, 2}, velocityChange);
  CHECK_FALSE(limited.converged);
  CHECK(limited.iterations == 2);
  CHECK(limited.relativeResidual > 1e-10);

  const Vector zero = Vector::Zero(system.size());
  velocityChange = zero;
  const PcgResult trivial =
      solver.solve(system.matrix, zero, system.filter, zero, {1e-2, 100}, velocityChange);
  CHECK(trivial.converged);
  CHECK(trivial.iterations == 0);
  CHECK(velocityChange.isZero(0.0));
}

TEST_CASE("Eigen's conjugate gradient on the prefiltered system agrees with the filtered PCG",
          "[solver][pcg]") {
  const ConstrainedSystem system = makeConstrainedSystem(8);
  const ReferenceSolveResult reference = solveEigenConjugateGradient(
      system.matrix, system.rightHandSide, system.filter, system.target, 1e-13, 10000);
  REQUIRE(reference.succeeded);
  FilteredPcg solver;
  Vector velocityChange = Vector::Zero(system.size());
  const PcgResult result = solver.solve(system.matrix, system.rightHandSide, system.filter,
                                        system.target, {1e-10, 5000}, velocityChange);
  const double difference =
      (velocityChange - reference.velocityChange).norm() / reference.velocityChange.norm();
  CAPTURE(reference.iterations, reference.relativeResidual, result.iterations, difference);
  CHECK(result.converged);
  CHECK(difference < 1e-7);
}

TEST_CASE("filtered PCG solves a system driven only by the constraint targets",
          "[solver][pcg]") {
  // Regression test for a cloth at rest in zero gravity whose pin starts to move: b = 0, z != 0.
  // The tolerance must be relative to the residual of the cold start dv = z, S (b - A z): a
  // reference built from S b alone is 0 here, and the solver used to stop at its start at once,
  // reporting convergence while the free particles had not responded to the moving pin.
  const ConstrainedSystem system = makeConstrainedSystem(9);
  SECTION("b = 0, z != 0 (b scaled by 1e-9 for contrast: that one is solved)") {
    for (const double bScale : {0.0, 1e-9}) {
      const Vector rightHandSide = bScale * system.rightHandSide;
      const Vector direct = directSolve(system, rightHandSide);
      FilteredPcg solver;
      Vector velocityChange = Vector::Zero(system.size());
      const PcgResult result = solver.solve(system.matrix, rightHandSide, system.filter,
                                            system.target, {1e-6, 1000}, velocityChange);
      const double error = (velocityChange - direct).norm() / direct.norm();
      CAPTURE(bScale, result.converged, result.iterations, result.relativeResidual, error);
      CHECK(error < 1e-4);
    }
  }
  SECTION("b = 0, z = 0, nonzero warm start: the solution is dv = 0") {
    std::mt19937 generator(9);
    const Vector zero = Vector::Zero(system.size());
    Vector velocityChange = uniformVector(generator, system.size(), -1.0, 1.0);
    FilteredPcg solver;
    const PcgResult result =
        solver.solve(system.matrix, zero, system.filter, zero, {1e-6, 1000}, velocityChange);
    CAPTURE(result.converged, result.iterations, velocityChange.norm());
    CHECK(velocityChange.norm() < 1e-6);
  }
}

TEST_CASE("filtered PCG from a warm start holds the constraints exactly after every solve",
          "[solver][pcg][constraints][warm-start]") {
  // warmStart = true: the solver filters the given dv and adds z (filtered_pcg.cpp), so a warm
  // start that violates the constraints must still leave (I - S_i) dv_i = z_i to round-off.
  const ConstrainedSystem system = makeConstrainedSystem(12);
  std::mt19937 generator(12);
  for (const double tolerance : {1e-1, 1e-2, 1e-4}) {
    for (const int maxIterations : {1, 3, 10}) {
      const Vector warmStart = uniformVector(generator, system.size(), -1.0, 1.0);
      REQUIRE(constraintViolation(system, warmStart) > 0.1);  // it does violate them
      Vector velocityChange = warmStart;
      FilteredPcg solver;
      const PcgResult result =
          solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                       {tolerance, maxIterations, true}, velocityChange);
      // The same solve from a cold start, to show the warm start was used at all.
      Vector coldStart = Vector::Zero(system.size());
      solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                   {tolerance, maxIterations, false}, coldStart);
      const double scale = std::max(velocityChange.lpNorm<Eigen::Infinity>(),
                                    system.target.lpNorm<Eigen::Infinity>());
      const double violation = constraintViolation(system, velocityChange);
      const double fromColdStart = (velocityChange - coldStart).norm() / coldStart.norm();
      CAPTURE(tolerance, maxIterations, result.iterations, result.converged, scale, violation,
              fromColdStart);
      CHECK(result.iterations <= maxIterations);
      CHECK(violation <= 1e-12 * scale);
      CHECK(fromColdStart > 1e-6);
    }
  }
}

TEST_CASE(
    "filtered PCG from a warm start matches a direct solve, and from the answer stops at once",
    "[solver][pcg][warm-start]") {
  for (unsigned seed = 13; seed <= 15; ++seed) {
    const ConstrainedSystem system = makeConstrainedSystem(seed);
    const Vector direct = directSolve(system, system.rightHandSide);
    std::mt19937 generator(seed);
    SECTION("a random warm start, tolerance 1e-10, seed " + std::to_string(seed)) {
      Vector velocityChange = uniformVector(generator, system.size(), -1.0, 1.0);
      FilteredPcg solver;
      const PcgResult result = solver.solve(system.matrix, system.rightHandSide, system.filter,
                                            system.target, {1e-10, 5000, true}, velocityChange);
      const double error = (velocityChange - direct).norm() / direct.norm();
      CAPTURE(seed, result.iterations, result.relativeResidual, error);
      CHECK(result.converged);
      CHECK(result.relativeResidual <= 1e-10);
      CHECK(error < 1e-7);
    }
    SECTION("the exact solution as warm start, seed " + std::to_string(seed)) {
      const double tolerance = 1e-6;
      FilteredPcg solver;
      Vector velocityChange = direct;
      const PcgResult warm = solver.solve(system.matrix, system.rightHandSide, system.filter,
                                          system.target, {tolerance, 5000, true}, velocityChange);
      // For contrast: from z the same tolerance takes many iterations.
      Vector coldStart = Vector::Zero(system.size());
      const PcgResult cold = solver.solve(system.matrix, system.rightHandSide, system.filter,
                                          system.target, {tolerance, 5000, false}, coldStart);
      const double error = (velocityChange - direct).norm() / direct.norm();
      CAPTURE(seed, warm.iterations, warm.relativeResidual, cold.iterations, error);
      CHECK(warm.converged);
      CHECK(warm.iterations <= 1);
      CHECK(cold.iterations > 10);
      CHECK(error < 1e-9);
    }
  }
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

TEST_CASE("filtered PCG matches a direct solve with a contact-like spring outside the pattern",
          "[solver][pcg][matrix]") {
  ConstrainedSystem system = makeConstrainedSystem(17);
  const Index n = system.asset->particleCount();
  const Vector withoutSpring = directSolve(system, system.rightHandSide);
  // A spring of stiffness k between two far-apart free particles: [[K, -K], [-K, K]], K = k I,
  // positive semidefinite, so A stays symmetric positive definite. Stiff enough to matter.
  const Index first = 1, second = n - 2;
  REQUIRE(system.matrix.pattern().findSlot(first, second) == -1);
  REQUIRE(std::find(system.filter.particles.begin(), system.filter.particles.end(), first) ==
          system.filter.particles.end());
  REQUIRE(std::find(system.filter.particles.begin(), system.filter.particles.end(), second) ==
          system.filter.particles.end());
  const Matrix3 spring = 2.0 * system.matrix.blockAt(first, first).norm() * Matrix3::Identity();
  system.matrix.addExtraBlock(first, first, spring);
  system.matrix.addExtraBlock(second, second, spring);
  system.matrix.addExtraBlock(first, second, -spring);
  system.matrix.addExtraBlock(second, first, -spring);
  REQUIRE(system.matrix.extraBlocks().size() == 2);

  const Vector direct = directSolve(system, system.rightHandSide);
  const double springEffect = (direct - withoutSpring).norm() / direct.norm();
  FilteredPcg solver;
  Vector velocityChange = Vector::Zero(system.size());
  const PcgResult result = solver.solve(system.matrix, system.rightHandSide, system.filter,
                                        system.target, {1e-10, 5000}, velocityChange);
  const double error = (velocityChange - direct).norm() / direct.norm();
  CAPTURE(result.iterations, result.relativeResidual, error, springEffect);
  CHECK(springEffect > 1e-3);  // the spring changes the answer, so dropping it would show
  CHECK(result.converged);
  CHECK(result.relativeResidual <= 1e-10);
  CHECK(error < 1e-7);
  CHECK(constraintViolation(system, velocityChange) < 1e-12 * direct.lpNorm<Eigen::Infinity>());
}
