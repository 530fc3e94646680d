#pragma once
// The material of a cloth: stiffnesses per unit rest area (so the same material behaves the same
// at every mesh resolution), damping, density and the rest-shape scaling of the paper's stretch
// condition. Defaults are the calibrated cloth of ../shared/docs/method.md section 9: about 1%
// strain at rest for a 1 m sheet of 0.1 kg/m^2 hanging from two corners.

namespace largesteps::cloth {

// Which bend energy a cloth uses: the paper's angle between the triangles of each interior edge
// (bend_energy.h), or the condition linear in the positions whose Hessian is constant
// (quadratic_bend_energy.h): equal for small folds, a fifth of the cost of a small cloth's step
// cheaper, softer at sharp folds.
enum class BendModel { Angle, Quadratic };

struct ClothMaterial {
  double density = 0.1;              ///< kg/m^2 of rest area
  double stretchStiffness = 5000.0;  ///< N/m; energy density (k/2)(|w| - b)^2 per m^2 of rest area
  double shearStiffness = 500.0;     ///< N/m; energy density (k/2)(wu . wv)^2 per m^2
  double bendStiffness = 1e-3;       ///< N m (J); see bend_energy.h for the edge scaling
  // Damping of each condition as a time constant: k_damping = dampingRatio * k (seconds).
  // The paper's damping d = -k_d dC/dx Cdot (its equation 11).
  double stretchDampingRatio = 0.02;  ///< s
  double shearDampingRatio = 0.02;    ///< s
  double bendDampingRatio = 0.02;     ///< s
  // The paper's by default; the game samples take the quadratic one (scene files' "bendModel").
  BendModel bendModel = BendModel::Angle;
  double stretchU = 1.0;  ///< bu: rest length factor along u (< 1 shrinks, > 1 lengthens)
  double stretchV = 1.0;  ///< bv: rest length factor along v
  // Strain limiting (strain_limiter.h): no step leaves a triangle stretched along u or v by more
  // than maxStretch, or compressed by more than maxCompression (|w| / rest - 1, dimensionless;
  // 0.1 is 10%). Real fabric barely stretches under its own weight, so the solver's own
  // stiffness keeps it far inside these almost everywhere; the bounds take out the spikes of an
  // impact without a smaller step. 0 turns a side off.
  double maxStretch = 0.10;      ///< dimensionless
  double maxCompression = 0.10;  ///< dimensionless
};

}  // namespace largesteps::cloth
