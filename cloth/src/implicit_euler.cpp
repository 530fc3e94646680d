#include "largesteps/cloth/implicit_euler.h"

#include "largesteps/cloth/stage_timer.h"

namespace largesteps::cloth {

ImplicitEuler::ImplicitEuler(const ClothAsset& asset) : matrix_(asset.pattern()) {
  elements_.resize(asset);
  const Index size = 3 * asset.particleCount();
  rightHandSide_.setZero(size);
  correction_.setZero(size);
  targetVelocityChange_.setZero(size);
}

void ImplicitEuler::prepare(const PcgSettings& solver) {
  if (solver.preconditioner == Preconditioner::Multigrid)
    solver_.prepare(matrix_, solver.multigrid);
}

void ImplicitEuler::step(const StepInputs& inputs, const ClothState& current, double stepSize,
                         ClothState& candidate, StepProfile& profile) {
  const double h = stepSize;
  const SystemCoefficients coefficients = SystemCoefficients::backwardEuler(h);
  {
    StageTimer timer(profile.msForces);
    // Filter S and targets z (paper section 5.1), then the element forces and Jacobians,
    // linearised about (x0, v0); w = h v0 + y carries the y term of equation 18.
    buildFilter(inputs.constraints, current.positions, current.velocities, h, filter_,
                targetVelocityChange_);
    correction_ = h * current.velocities + inputs.positionCorrection;
    evaluateElements(inputs.asset, inputs.forces, current.positions, current.velocities,
                     correction_, coefficients, elements_, inputs.threads);
  }
  {
    StageTimer timer(profile.msAssembly);
    // A = M + h D + h^2 K, b = h (f0 - K (h v0 + y))  (equation 15 with 18).
    assembleSystem(inputs.asset, elements_, coefficients, inputs.masses, inputs.externalForce,
                   &matrix_, rightHandSide_, inputs.threads);
    if (inputs.air != nullptr) {
      // Air: b += h f_air, A += -h df_drag/dv (lift and the position dependence explicit).
      addAirTerms(inputs.asset, *inputs.air, current.positions, current.velocities, current.time,
                  coefficients, &matrix_, rightHandSide_);
    }
    if (ContactTerms* terms = inputs.contacts) {
      // Contact springs and friction, linearised the same way (contact_response.h).
      addContactSprings(*terms->springs, *terms->settings, h, inputs.masses, current.velocities,
                        inputs.positionCorrection, matrix_, rightHandSide_);
      addFriction(*terms->contacts, *terms->friction, h, current.velocities, matrix_,
                  rightHandSide_);
      matrix_.mergeExtraBlocks();
      terms->system = &matrix_;
    }
  }
  {
    StageTimer timer(profile.msSolve);
    candidate.lastVelocityChange = current.lastVelocityChange;
    const PcgResult result =
        inputs.solver.preconditioner == Preconditioner::Multigrid
            ? solver_.solve(matrix_, rightHandSide_, filter_, targetVelocityChange_, inputs.solver,
                            inputs.threads, candidate.lastVelocityChange, &inputs.masses)
            : paperSolver_.solve(matrix_, rightHandSide_, filter_, targetVelocityChange_,
                                 inputs.solver, candidate.lastVelocityChange, &inputs.masses);
    profile.cgIterations = result.iterations;
    profile.cgResidual = result.relativeResidual;
    // A solve that converged before the error estimate had its errorDelay iterations found the
    // exact answer (a vanished residual, or nothing to solve).
    const bool exact = result.converged && result.iterations < inputs.solver.errorDelay;
    profile.solveError = exact ? 0.0
                         : inputs.solver.stoppingRule == StoppingRule::EnergyError
                             ? result.estimatedError
                             : result.relativeResidual;
    profile.solveConverged = result.converged;
    if (inputs.contacts != nullptr && inputs.contacts->constraintImpulse != nullptr) {
      // What the constraints did: A dv - b, nonzero (beyond the tolerance) only along the
      // constrained directions (the paper's section 5.3 reads contact release from it).
      Vector& impulse = *inputs.contacts->constraintImpulse;
      matrix_.multiply(candidate.lastVelocityChange, impulse);
      impulse -= rightHandSide_;
    }
  }
  {
    StageTimer timer(profile.msIntegrate);
    candidate.velocities = current.velocities + candidate.lastVelocityChange;
    candidate.positions = current.positions + h * candidate.velocities + inputs.positionCorrection;
    candidate.time = current.time + h;
  }
}

}  // namespace largesteps::cloth
