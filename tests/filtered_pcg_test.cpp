// Checks of the filtered PCG (../shared/docs/method.md sections 4 and 7) against two references
// on the prefiltered system (S A S + I - S) y = S (b - A z), dv = y + z: a direct sparse LDL^T
// solve and Eigen's conjugate gradient, both from largesteps/cloth/reference_solver.h (itself
// checked in block_matrix_test.cpp). Constraint exactness, (I - S_i) dv_i = z_i, must hold after
// every solve whatever the tolerance, iteration count and start (cold from z, or warm). Shared
// helpers: solver_test_support.h.

#include <algorithm>
#include <string>

#include "finite_difference.h"
#include "largesteps/cloth/filtered_pcg.h"
#include "largesteps/cloth/reference_solver.h"
#include "solver_test_support.h"

using namespace largesteps::cloth;
using largesteps::testing::ConstrainedSystem;
using largesteps::testing::constraintViolation;
using largesteps::testing::makeConstrainedSystem;
using largesteps::testing::uniformVector;

namespace {

// The paper's solver with the residual rule, as these tests were written for it.
PcgSettings paperSettings(double tolerance, int maxIterations, bool warmStart = false) {
  PcgSettings settings = PcgSettings::paper();
  settings.tolerance = tolerance;
  settings.maxIterations = maxIterations;
  settings.warmStart = warmStart;
  return settings;
}

// dv from the library's direct solve of the prefiltered system, which must succeed.
Vector directSolve(const ConstrainedSystem& system, const Vector& rightHandSide) {
  const ReferenceSolveResult direct =
      solveDirect(system.matrix, rightHandSide, system.filter, system.target);
  REQUIRE(direct.succeeded);
  return direct.velocityChange;
}

}  // namespace

TEST_CASE("filtered PCG matches a direct solve of the prefiltered system", "[solver][pcg]") {
  for (unsigned seed = 3; seed <= 5; ++seed) {
    const ConstrainedSystem system = makeConstrainedSystem(seed);
    const Vector direct = directSolve(system, system.rightHandSide);
    REQUIRE(constraintViolation(system, direct) < 1e-12 * direct.norm());
    FilteredPcg solver;
    Vector velocityChange = Vector::Zero(system.size());
    const PcgResult result =
        solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                     paperSettings(1e-10, 5000), velocityChange);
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
                       paperSettings(tolerance, maxIterations), velocityChange);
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
                                         system.target, paperSettings(1e-10, 2), velocityChange);
  CHECK_FALSE(limited.converged);
  CHECK(limited.iterations == 2);
  CHECK(limited.relativeResidual > 1e-10);

  const Vector zero = Vector::Zero(system.size());
  velocityChange = zero;
  const PcgResult trivial = solver.solve(system.matrix, zero, system.filter, zero,
                                         paperSettings(1e-2, 100), velocityChange);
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
                                        system.target, paperSettings(1e-10, 5000), velocityChange);
  const double difference =
      (velocityChange - reference.velocityChange).norm() / reference.velocityChange.norm();
  CAPTURE(reference.iterations, reference.relativeResidual, result.iterations, difference);
  CHECK(result.converged);
  CHECK(difference < 1e-7);
}

TEST_CASE("filtered PCG solves a system driven only by the constraint targets", "[solver][pcg]") {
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
      const PcgResult result =
          solver.solve(system.matrix, rightHandSide, system.filter, system.target,
                       paperSettings(1e-6, 1000), velocityChange);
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
    const PcgResult result = solver.solve(system.matrix, zero, system.filter, zero,
                                          paperSettings(1e-6, 1000), velocityChange);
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
                       paperSettings(tolerance, maxIterations, true), velocityChange);
      // The same solve from a cold start, to show the warm start was used at all.
      Vector coldStart = Vector::Zero(system.size());
      solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                   paperSettings(tolerance, maxIterations, false), coldStart);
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
      const PcgResult result =
          solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                       paperSettings(1e-10, 5000, true), velocityChange);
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
      const PcgResult warm =
          solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                       paperSettings(tolerance, 5000, true), velocityChange);
      // For contrast: from z the same tolerance takes many iterations.
      Vector coldStart = Vector::Zero(system.size());
      const PcgResult cold =
          solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                       paperSettings(tolerance, 5000, false), coldStart);
      const double error = (velocityChange - direct).norm() / direct.norm();
      CAPTURE(seed, warm.iterations, warm.relativeResidual, cold.iterations, error);
      CHECK(warm.converged);
      CHECK(warm.iterations <= 1);
      CHECK(cold.iterations > 10);
      CHECK(error < 1e-9);
    }
  }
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
                                        system.target, paperSettings(1e-10, 5000), velocityChange);
  const double error = (velocityChange - direct).norm() / direct.norm();
  CAPTURE(result.iterations, result.relativeResidual, error, springEffect);
  CHECK(springEffect > 1e-3);  // the spring changes the answer, so dropping it would show
  CHECK(result.converged);
  CHECK(result.relativeResidual <= 1e-10);
  CHECK(error < 1e-7);
  CHECK(constraintViolation(system, velocityChange) < 1e-12 * direct.lpNorm<Eigen::Infinity>());
}
