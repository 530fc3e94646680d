// Checks of the default linear solver, the multigrid-preconditioned PCG on the prefiltered system
// (prefiltered_pcg.h), against the direct sparse LDL^T solve of the same system
// (reference_solver.h, itself checked in block_matrix_test.cpp). Constraint exactness,
// (I - S_i) dv_i = z_i, must hold after every solve; the EnergyError rule at its default
// tolerance must leave dv within 5% of the exact solve on a 32x32 hanging sheet; and the result
// must not depend on the thread count. Shared helpers: solver_test_support.h.

#include <catch2/catch.hpp>

#include <algorithm>
#include <iostream>
#include <string>

#include "finite_difference.h"
#include "largesteps/cloth/implicit_euler.h"
#include "largesteps/cloth/prefiltered_pcg.h"
#include "largesteps/cloth/reference_solver.h"
#include "scene_test_support.h"
#include "solver_test_support.h"

using namespace largesteps::cloth;
using largesteps::testing::addContactSprings;
using largesteps::testing::ConstrainedSystem;
using largesteps::testing::constraintViolation;
using largesteps::testing::makeConstrainedSystem;
using largesteps::testing::randomUnitVector;
using largesteps::testing::uniformVector;

namespace {

PcgSettings tightSettings(StoppingRule rule, bool warmStart = false) {
  PcgSettings settings;  // the multigrid preconditioner
  settings.stoppingRule = rule;
  settings.tolerance = 1e-10;
  settings.warmStart = warmStart;
  return settings;
}

Vector directSolve(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                   const ParticleFilter& filter, const Vector& target) {
  const ReferenceSolveResult direct = solveDirect(matrix, rightHandSide, filter, target);
  REQUIRE(direct.succeeded);
  return direct.velocityChange;
}

// |x|_m = sqrt(sum_i m_i |x_i|^2).
double massNorm(const Vector& vector, const std::vector<double>& masses) {
  double sum = 0.0;
  for (std::size_t i = 0; i < masses.size(); ++i) {
    sum += masses[i] * particle(vector, static_cast<Index>(i)).squaredNorm();
  }
  return std::sqrt(sum);
}

// The last system of a hanging sheet after some frames, with its filter and z in the fields
// constraintViolation reads.
struct SceneSystem {
  BlockSparseMatrix matrix;
  Vector rightHandSide;
  ConstrainedSystem constraints;  // filter and target only
  std::vector<double> masses;
};

SceneSystem hangingSheetSystem(int resolution, int frames) {
  largesteps::samples::SceneOptions options;
  options.resolution = resolution;
  largesteps::engine::Scene scene = largesteps::samples::buildHangingSheet(options);
  largesteps::testing::runFrames(scene, frames);
  const Cloth& sheet = largesteps::testing::firstCloth(scene);
  const auto& integrator = dynamic_cast<const ImplicitEuler&>(sheet.integrator());
  SceneSystem system{integrator.lastMatrix(), integrator.lastRightHandSide(), {}, sheet.masses()};
  system.constraints.filter = integrator.lastFilter();
  system.constraints.target = integrator.lastTargetVelocityChange();
  return system;
}

// Solves to 1e-10 by both rules; dv must match `direct` and hold the constraints exactly.
void checkTightSolves(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                      const ConstrainedSystem& constraints, const Vector& direct,
                      const std::vector<double>* masses = nullptr, int maxLevels = 10) {
  for (const StoppingRule rule : {StoppingRule::EnergyError, StoppingRule::Residual}) {
    PrefilteredPcg solver;
    Vector velocityChange = Vector::Zero(direct.size());
    PcgSettings settings = tightSettings(rule);
    settings.multigrid.maxLevels = maxLevels;
    const PcgResult result = solver.solve(matrix, rightHandSide, constraints.filter,
                                          constraints.target, settings, 1, velocityChange, masses);
    const double error = (velocityChange - direct).norm() / direct.norm();
    const double violation = constraintViolation(constraints, velocityChange);
    CAPTURE(matrix.rows(), solver.multigrid().levelCount(), static_cast<int>(rule),
            result.iterations, result.relativeResidual, result.estimatedError, error, violation);
    CHECK(result.converged);
    CHECK(error < 1e-7);
    CHECK(violation < 1e-12 * direct.lpNorm<Eigen::Infinity>());
  }
}

}  // namespace

TEST_CASE("prefiltered PCG matches a direct solve and holds the constraints exactly",
          "[solver][prefiltered]") {
  for (unsigned seed = 31; seed <= 34; ++seed) {
    const ConstrainedSystem system = makeConstrainedSystem(seed);
    const Vector direct =
        directSolve(system.matrix, system.rightHandSide, system.filter, system.target);
    checkTightSolves(system.matrix, system.rightHandSide, system, direct);
  }
  // The 6x6 systems have two levels (the coarse one solved directly); hanging sheets of 16x16
  // and 32x32 have three and four, so the W-cycle revisits coarse levels as in default solves.
  for (const int resolution : {16, 32}) {
    const SceneSystem system = hangingSheetSystem(resolution, 5);
    MultigridPreconditioner levels;
    levels.build(system.matrix.sharedPattern(), MultigridSettings{});
    CHECK(levels.levelCount() >= 3);
    const Vector direct = directSolve(system.matrix, system.rightHandSide,
                                      system.constraints.filter, system.constraints.target);
    checkTightSolves(system.matrix, system.rightHandSide, system.constraints, direct,
                     &system.masses);
  }
  // Capped at two levels, a 64x64 sheet's coarsest level (1024 rows) is too large to factor
  // densely and is relaxed instead; the solve still converges to the exact answer.
  const SceneSystem large = hangingSheetSystem(64, 3);
  const Vector direct = directSolve(large.matrix, large.rightHandSide, large.constraints.filter,
                                    large.constraints.target);
  checkTightSolves(large.matrix, large.rightHandSide, large.constraints, direct, &large.masses, 2);
}

TEST_CASE("prefiltered PCG matches a direct solve with stiff contact-like blocks off the pattern",
          "[solver][prefiltered][matrix]") {
  // Springs 10x and 1000x A's largest diagonal entry, some touching constrained particles.
  auto check = [](BlockSparseMatrix matrix, const Vector& rightHandSide,
                  const ConstrainedSystem& constraints, double stiffnessFactor,
                  const std::vector<std::pair<Index, Index>>& pairs, unsigned seed) {
    const ParticleFilter& filter = constraints.filter;
    const Vector& target = constraints.target;
    const Vector withoutSprings = directSolve(matrix, rightHandSide, filter, target);
    std::mt19937 generator(seed);
    addContactSprings(matrix, stiffnessFactor, pairs, 4, generator);
    REQUIRE(matrix.extraBlocks().size() == 2 * (pairs.size() + 4));
    const Vector direct = directSolve(matrix, rightHandSide, filter, target);
    const double springEffect = (direct - withoutSprings).norm() / direct.norm();
    CAPTURE(stiffnessFactor, seed, springEffect);
    CHECK(springEffect > 1e-3);  // the springs change the answer, so dropping them would show
    checkTightSolves(matrix, rightHandSide, constraints, direct);
  };
  for (const double stiffnessFactor : {10.0, 1000.0}) {
    for (unsigned seed = 35; seed <= 37; ++seed) {
      // The pinned corner 0 with 21, the plane particle 5 with the line particle 30.
      const ConstrainedSystem system = makeConstrainedSystem(seed);
      check(system.matrix, system.rightHandSide, system, stiffnessFactor, {{0, 21}, {5, 30}}, seed);
    }
    // Three levels: both pinned corners, 0 and 15, with particles far from them.
    const SceneSystem sheet = hangingSheetSystem(16, 5);
    check(sheet.matrix, sheet.rightHandSide, sheet.constraints, stiffnessFactor,
          {{0, 200}, {15, 215}}, 38);
  }
}

TEST_CASE("prefiltered PCG solves a system driven only by a moving constraint",
          "[solver][prefiltered]") {
  // b = 0, z != 0: the free particles must respond to the moving pin (dv != z).
  const ConstrainedSystem system = makeConstrainedSystem(38);
  const Vector zero = Vector::Zero(system.size());
  const Vector direct = directSolve(system.matrix, zero, system.filter, system.target);
  REQUIRE((direct - system.target).norm() > 0.1 * direct.norm());
  for (const bool tight : {true, false}) {
    const PcgSettings settings = tight ? tightSettings(StoppingRule::EnergyError) : PcgSettings{};
    PrefilteredPcg solver;
    Vector velocityChange = Vector::Zero(system.size());
    const PcgResult result = solver.solve(system.matrix, zero, system.filter, system.target,
                                          settings, 1, velocityChange);
    const double error = (velocityChange - direct).norm() / direct.norm();
    CAPTURE(tight, result.iterations, result.converged, error);
    CHECK(result.converged);
    CHECK(result.iterations > 0);
    CHECK(error < (tight ? 1e-7 : settings.tolerance));
    CHECK(constraintViolation(system, velocityChange) < 1e-12 * direct.lpNorm<Eigen::Infinity>());
  }
}

TEST_CASE("the default solve leaves dv within 5% of an exact solve on a 32x32 hanging sheet",
          "[solver][prefiltered][scene]") {
  largesteps::samples::SceneOptions options;  // defaults: 32x32, multigrid, EnergyError at 0.03
  REQUIRE(options.resolution == 32);
  REQUIRE(options.cloth.solver.preconditioner == Preconditioner::Multigrid);
  REQUIRE(options.cloth.solver.stoppingRule == StoppingRule::EnergyError);
  REQUIRE(options.cloth.solver.tolerance == 0.03);
  largesteps::engine::Scene scene = largesteps::samples::buildHangingSheet(options);
  const Cloth& sheet = largesteps::testing::firstCloth(scene);
  const auto& integrator = dynamic_cast<const ImplicitEuler&>(sheet.integrator());
  double worstError = 0.0, worstMassError = 0.0, worstRatio = 0.0;
  int systems = 0, estimateAtLeastTrue = 0;
  for (int frame = 1; frame <= 20; ++frame) {
    largesteps::testing::runFrames(scene, 1);
    if (frame % 2 != 0)
      continue;  // every other frame: the swing's first two thirds of a second
    const BlockSparseMatrix& matrix = integrator.lastMatrix();
    const Vector& rightHandSide = integrator.lastRightHandSide();
    const ParticleFilter& filter = integrator.lastFilter();
    const Vector& target = integrator.lastTargetVelocityChange();
    const Vector direct = directSolve(matrix, rightHandSide, filter, target);
    PrefilteredPcg solver;
    Vector velocityChange = Vector::Zero(direct.size());
    const PcgResult result = solver.solve(matrix, rightHandSide, filter, target, PcgSettings{}, 1,
                                          velocityChange, &sheet.masses());
    const double error = (velocityChange - direct).norm() / direct.norm();
    const double massError = massNorm(velocityChange - direct, sheet.masses()) /
                             massNorm(velocityChange, sheet.masses());
    CAPTURE(frame, result.iterations, result.estimatedError, error, massError);
    CHECK(result.converged);
    CHECK(error <= 0.05);
    CHECK(massError <= 2.0 * result.estimatedError);
    ++systems;
    if (result.estimatedError >= massError)
      ++estimateAtLeastTrue;
    worstError = std::max(worstError, error);
    worstMassError = std::max(worstMassError, massError);
    worstRatio = std::max(worstRatio, massError / result.estimatedError);
    std::cout << "32x32 frame " << frame << ": " << result.iterations << " iterations, error "
              << error << ", mass-norm error " << massError << ", estimate "
              << result.estimatedError << "\n";
  }
  std::cout << "32x32 worst: error " << worstError << ", mass-norm error " << worstMassError
            << ", true/estimate " << worstRatio << ", estimate >= true in " << estimateAtLeastTrue
            << " of " << systems << "\n";
  CAPTURE(worstError, worstMassError, worstRatio, estimateAtLeastTrue, systems);
  CHECK(2 * estimateAtLeastTrue > systems);  // an estimate: it may fall short, but rarely
}

TEST_CASE("prefiltered PCG gives the same bits on one thread and on two", "[solver][prefiltered]") {
  // A 64x64 hanging sheet: 4096 rows, above kParallelThreshold, so the products, dots and
  // multigrid transfers take the parallel path. (Its colours hold about 600 rows each, so the
  // Gauss-Seidel sweeps stay serial; multigrid_test.cpp covers those at 128x128.)
  const SceneSystem system = hangingSheetSystem(64, 3);
  const ParticleFilter& filter = system.constraints.filter;
  const Vector& target = system.constraints.target;
  REQUIRE(system.matrix.rows() >= 4096);
  PrefilteredPcg single, dual;
  Vector outSingle = Vector::Zero(target.size()), outDual = outSingle;
  const PcgResult resultSingle = single.solve(system.matrix, system.rightHandSide, filter, target,
                                              PcgSettings{}, 1, outSingle, &system.masses);
  const PcgResult resultDual = dual.solve(system.matrix, system.rightHandSide, filter, target,
                                          PcgSettings{}, 2, outDual, &system.masses);
  const Eigen::Index differing = (outSingle.array() != outDual.array()).count();
  CAPTURE(single.multigrid().levelColours(0), resultSingle.iterations, resultDual.iterations,
          differing);
  CHECK(resultSingle.converged);
  CHECK(resultSingle.iterations > 1);
  CHECK(resultSingle.iterations == resultDual.iterations);
  CHECK(resultSingle.estimatedError == resultDual.estimatedError);
  CHECK(differing == 0);
}

TEST_CASE("a prepared solver builds its hierarchy before the first solve, which gives the same bits",
          "[solver][prefiltered]") {
  // The cloth prepares its solver at construction (Integrator::prepare), so that the first
  // frame does not pay for the multigrid hierarchy: the solve that follows must be the one an
  // unprepared solver gives, bit for bit.
  const SceneSystem system = hangingSheetSystem(32, 3);
  const ParticleFilter& filter = system.constraints.filter;
  const Vector& target = system.constraints.target;
  PrefilteredPcg prepared, fresh;
  CHECK(prepared.multigrid().builtFor() == nullptr);
  prepared.prepare(system.matrix, PcgSettings{}.multigrid);
  REQUIRE(prepared.multigrid().builtFor() == &system.matrix.pattern());
  Vector outPrepared = Vector::Zero(target.size()), outFresh = outPrepared;
  const PcgResult resultPrepared = prepared.solve(system.matrix, system.rightHandSide, filter,
                                                  target, PcgSettings{}, 1, outPrepared,
                                                  &system.masses);
  const PcgResult resultFresh = fresh.solve(system.matrix, system.rightHandSide, filter, target,
                                            PcgSettings{}, 1, outFresh, &system.masses);
  CHECK(resultPrepared.iterations == resultFresh.iterations);
  CHECK((outPrepared.array() != outFresh.array()).count() == 0);

  // And a cloth is constructed so: its implicit integrator's hierarchy is built before a frame.
  const ClothSettings settings;
  const Cloth cloth(ClothAsset::fromMesh(makeGridSheet(8, 0.5, 0.5, Vector3::Zero(),
                                                       Vector3::UnitZ())),
                    settings);
  const auto& implicit = dynamic_cast<const ImplicitEuler&>(cloth.integrator());
  CHECK(implicit.multigridSolver().multigrid().builtFor() == &implicit.lastMatrix().pattern());
}

TEST_CASE("prefiltered PCG from a warm start reaches the same answer as from a cold start",
          "[solver][prefiltered][warm-start]") {
  for (unsigned seed = 39; seed <= 41; ++seed) {
    const ConstrainedSystem system = makeConstrainedSystem(seed);
    const Vector direct =
        directSolve(system.matrix, system.rightHandSide, system.filter, system.target);
    std::mt19937 generator(seed);
    PrefilteredPcg solver;
    Vector cold = Vector::Zero(system.size());
    const PcgResult coldResult =
        solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                     tightSettings(StoppingRule::EnergyError), 1, cold);
    // A random warm start that violates the constraints: the solver must replace their part.
    Vector warm = uniformVector(generator, system.size(), -1.0, 1.0);
    REQUIRE(constraintViolation(system, warm) > 0.1);
    const PcgResult warmResult =
        solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                     tightSettings(StoppingRule::EnergyError, true), 1, warm);
    // From the exact answer it stops after the rule's delay of errorDelay steps.
    Vector exact = direct;
    const PcgResult exactResult =
        solver.solve(system.matrix, system.rightHandSide, system.filter, system.target,
                     tightSettings(StoppingRule::EnergyError, true), 1, exact);
    const double difference = (warm - cold).norm() / cold.norm();
    const double error = (warm - direct).norm() / direct.norm();
    const double exactError = (exact - direct).norm() / direct.norm();
    CAPTURE(seed, coldResult.iterations, warmResult.iterations, exactResult.iterations, difference,
            error, exactError);
    CHECK(coldResult.converged);
    CHECK(warmResult.converged);
    CHECK(difference < 1e-7);
    CHECK(error < 1e-7);
    CHECK(constraintViolation(system, warm) < 1e-12 * direct.lpNorm<Eigen::Infinity>());
    CHECK(exactResult.converged);
    CHECK(exactResult.iterations <= tightSettings(StoppingRule::EnergyError).errorDelay);
    CHECK(exactResult.iterations < coldResult.iterations);
    CHECK(exactError < 1e-9);
  }
}

TEST_CASE("prefiltered PCG reports an exhausted iteration limit", "[solver][prefiltered]") {
  const ConstrainedSystem system = makeConstrainedSystem(42);
  for (const StoppingRule rule : {StoppingRule::EnergyError, StoppingRule::Residual}) {
    PcgSettings settings = tightSettings(rule);
    settings.maxIterations = 2;
    PrefilteredPcg solver;
    Vector velocityChange = Vector::Zero(system.size());
    const PcgResult result = solver.solve(system.matrix, system.rightHandSide, system.filter,
                                          system.target, settings, 1, velocityChange);
    CAPTURE(static_cast<int>(rule), result.iterations, result.relativeResidual,
            result.estimatedError);
    CHECK_FALSE(result.converged);
    CHECK(result.iterations == 2);
    CHECK(result.relativeResidual > 1e-10);
    CHECK(constraintViolation(system, velocityChange) <
          1e-12 * system.target.lpNorm<Eigen::Infinity>());
  }
}
