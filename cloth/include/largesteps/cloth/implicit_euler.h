#pragma once
// The paper's step: linearised backward Euler (its equations 15-18), one linear solve, no
// Newton iterations:
//   (M - h df/dv - h^2 df/dx) dv = h (f0 + h df/dx v0 + df/dx y)
//   v1 = v0 + dv,  x1 = x0 + h v1 + y
// solved by a PCG that holds the constraints exactly: the multigrid-preconditioned prefiltered
// PCG by default, the paper's block-Jacobi filtered PCG when the settings ask for it.

#include "largesteps/cloth/filtered_pcg.h"
#include "largesteps/cloth/integrator.h"
#include "largesteps/cloth/prefiltered_pcg.h"

namespace largesteps::cloth {

class ImplicitEuler final : public Integrator {
 public:
  explicit ImplicitEuler(const ClothAsset& asset);
  std::string name() const override { return "implicit"; }
  void step(const StepInputs& inputs, const ClothState& current, double stepSize,
            ClothState& candidate, StepProfile& profile) override;
  void prepare(const PcgSettings& solver) override;

  // The system of the last step, for tests and for the solver comparison in the benchmark.
  const BlockSparseMatrix& lastMatrix() const { return matrix_; }
  const Vector& lastRightHandSide() const { return rightHandSide_; }
  const ParticleFilter& lastFilter() const { return filter_; }
  const Vector& lastTargetVelocityChange() const { return targetVelocityChange_; }
  const PrefilteredPcg& multigridSolver() const { return solver_; }

 private:
  ElementBuffers elements_;
  BlockSparseMatrix matrix_;
  Vector rightHandSide_, correction_, targetVelocityChange_;
  ParticleFilter filter_;
  FilteredPcg paperSolver_;  // PcgSettings::preconditioner == BlockJacobi
  PrefilteredPcg solver_;    // == Multigrid
};

}  // namespace largesteps::cloth
