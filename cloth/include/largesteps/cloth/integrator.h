#pragma once
// One interface for every time integrator, so that the adaptive stepper, the engine and the
// comparison charts treat them alike. An integrator takes the state and a step size and
// produces a candidate state; it never decides whether the candidate is kept.

#include <memory>
#include <string>
#include <vector>

#include "largesteps/cloth/aerodynamics.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/cloth_state.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/contact_response.h"
#include "largesteps/cloth/force_model.h"
#include "largesteps/cloth/solver_settings.h"
#include "largesteps/cloth/step_profile.h"
#include "largesteps/cloth/strain_limiter.h"

namespace largesteps::cloth {

// Everything a step reads besides the state. Borrowed for the call, never stored.
struct StepInputs {
  const ClothAsset& asset;
  const ForceModel& forces;
  const std::vector<double>& masses;  // kg per particle
  const Vector& externalForce;        // N, 3n (gravity)
  const std::vector<ParticleConstraint>& constraints;
  const Vector& positionCorrection;  // y (m, 3n), zero unless a collision sets it
  const PcgSettings& solver;
  int threads = 1;  // for the element loops, the assembly and the solve (parallel.h)
  // Contact springs and friction to add to A and b, and where to write the constraint
  // impulses; null without contact (an integrator without a linear system ignores the terms).
  ContactTerms* contacts = nullptr;
  // Air drag and lift (aerodynamics.h), null when the air is off; evaluated at the step's start
  // state and time (ClothState::time). The implicit step adds the drag's velocity Jacobian to A,
  // the explicit one the force alone.
  const AirSettings* air = nullptr;
  // The material's strain bounds: the stepper limits every candidate to them
  // (strain_limiter.h); zero bounds: no strain limiting.
  StrainBounds strainBounds;
  // Per contact constraint (those after the user's): 1 where the contact lies on a body the
  // cloth pushes. The strain limiter may move such a particle along the contact's normal, and
  // the body follows it (contact_stage.h); null where the cloth pushes no body that follows.
  const std::vector<char>* contactsMoveBodies = nullptr;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  // Writes the state after one step of `stepSize` from `current` into `candidate`; fills the
  // per-stage times, the solve figures (if any) and solveConverged of `profile`.
  virtual void step(const StepInputs& inputs, const ClothState& current, double stepSize,
                    ClothState& candidate, StepProfile& profile) = 0;
  // Builds now what the solver keeps from step to step for these settings (the multigrid
  // hierarchy of the asset's matrix pattern), so that the first step costs what later ones do.
  // Nothing by default; a step with other settings rebuilds as needed.
  virtual void prepare(const PcgSettings& solver) { (void)solver; }
};

enum class IntegratorKind { ImplicitEuler, SymplecticEuler };

std::unique_ptr<Integrator> makeIntegrator(IntegratorKind kind, const ClothAsset& asset);
// "implicit" or "explicit"; false when the name is unknown.
bool parseIntegratorKind(const std::string& name, IntegratorKind& kind);

}  // namespace largesteps::cloth
