#pragma once
// Explicit symplectic Euler on the same forces, for comparison: v1 = v0 + h M^-1 f(x0, v0),
// x1 = x0 + h v1, with the same filter so constrained particles move as prescribed. Its step is
// bounded by the stiffest force: on the calibrated material about 1e-4 s without damping and
// 1e-7 s with it (method.md section 9). The stability tests show it diverging at one step per
// frame on stiff cloth and holding at 2e-6 s on an 8x8 sheet.

#include "largesteps/cloth/integrator.h"

namespace largesteps::cloth {

class SymplecticEuler final : public Integrator {
 public:
  explicit SymplecticEuler(const ClothAsset& asset);
  std::string name() const override { return "explicit"; }
  void step(const StepInputs& inputs, const ClothState& current, double stepSize,
            ClothState& candidate, StepProfile& profile) override;

 private:
  ElementBuffers elements_;
  Vector force_, targetVelocityChange_;
  ParticleFilter filter_;
};

}  // namespace largesteps::cloth
