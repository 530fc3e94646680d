#include "largesteps/cloth/symplectic_euler.h"

#include "largesteps/cloth/stage_timer.h"

namespace largesteps::cloth {

SymplecticEuler::SymplecticEuler(const ClothAsset& asset) {
  elements_.resize(asset);
  force_.setZero(3 * asset.particleCount());
  targetVelocityChange_.setZero(3 * asset.particleCount());
}

void SymplecticEuler::step(const StepInputs& inputs, const ClothState& current, double stepSize,
                           ClothState& candidate, StepProfile& profile) {
  const double h = stepSize;
  const SystemCoefficients coefficients = SystemCoefficients::forcesOnly();
  {
    StageTimer timer(profile.msForces);
    buildFilter(inputs.constraints, current.positions, current.velocities, h, filter_,
                targetVelocityChange_);
    evaluateElements(inputs.asset, inputs.forces, current.positions, current.velocities, Vector(),
                     coefficients, elements_);
  }
  {
    StageTimer timer(profile.msAssembly);
    assembleSystem(inputs.asset, elements_, coefficients, inputs.masses, inputs.externalForce,
                   nullptr, force_);
    if (inputs.air != nullptr) {
      addAirTerms(inputs.asset, *inputs.air, current.positions, current.velocities, current.time,
                  coefficients, nullptr, force_);
    }
  }
  {
    StageTimer timer(profile.msIntegrate);
    // dv = S (h M^-1 f) + z: the same filter as the implicit solve.
    Vector& velocityChange = candidate.lastVelocityChange;
    velocityChange.resize(force_.size());
    for (Index i = 0; i < inputs.asset.particleCount(); ++i) {
      particle(velocityChange, i) = (h / inputs.masses[i]) * particle(force_, i);
    }
    filter_.apply(velocityChange);
    velocityChange += targetVelocityChange_;
    candidate.velocities = current.velocities + velocityChange;
    candidate.positions = current.positions + h * candidate.velocities + inputs.positionCorrection;
    candidate.time = current.time + h;
  }
  profile.cgIterations = 0;
  profile.solveConverged = true;
}

}  // namespace largesteps::cloth
