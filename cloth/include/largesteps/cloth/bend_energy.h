#pragma once
// The paper's bend condition (its section 4.3): C = theta, the signed angle between the normals
// of the two triangles of an interior edge (stencil in cloth_asset.h),
//   sin theta = (nA x nB) . e^,  cos theta = nA . nB,
//   E = s (k/2) (theta - theta0)^2,  s = |e|^2 / (area A + area B)  (rest values, see
//   cloth_asset.h: with it k is the bending modulus, energy (k/2) kappa^2 per m^2).
// The gradient of theta is exact (a rigid rotation of either wing about the edge):
//   dtheta/dx2 = -nA/hA, dtheta/dx3 = -nB/hB  (h: the heights of x2 and x3 over the edge),
//   dtheta/dx0 = -(1 - tA) dtheta/dx2 - (1 - tB) dtheta/dx3,
//   dtheta/dx1 = -tA dtheta/dx2 - tB dtheta/dx3,
// with tA, tB the positions of x2 and x3 projected onto the edge (0 at x0, 1 at x1).
// The Jacobian is Gauss-Newton: stiffness = s k g g^T with g = dtheta/dx, dropping the term
// s k (theta - theta0) d2theta/dx2. This is the paper's simplification (it treats normals and
// edge length as constant when differentiating); the dropped term vanishes at the rest angle
// and its absence keeps the stencil positive semidefinite at every angle. Damping: the paper's
// d = -k_d s g thetaDot, with dd/dv = -k_d s g g^T; its dd/dx term is dropped for the same reason.

#include <array>
#include <vector>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/system_coefficients.h"
#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

struct BendResponse {
  double energy = 0.0;                        // J
  double angle = 0.0;                         // theta, rad
  Vector12 angleGradient = Vector12::Zero();  // dtheta/dx, 1/m, corners x0..x3
  Vector12 force = Vector12::Zero();          // elastic plus damping force on the corners, N
  double forceMagnitude = 0.0;                // force = -forceMagnitude g, J (N m)
  double stiffnessScale = 0.0;                // stiffness = stiffnessScale g g^T, J
  double dampingScale = 0.0;                  // damping = dampingScale g g^T, J s
};

struct BendEnergy {
  double stiffness;           // k, N m
  double dampingCoefficient;  // k_d, N m s

  // positions and velocities hold the four corners x0..x3 stacked (12 entries).
  BendResponse evaluate(const Vector12& positions, const Vector12& velocities, double energyScale,
                        double restAngle) const;
};

// The signed dihedral angle of a stencil (rad), for tests and diagnostics.
double bendAngle(const Vector12& positions);

// What one stencil adds to A and b (system_coefficients.h): A_e = matrixScale g g^T and
// b_e = -rightHandSide g, g = dtheta/dx (all zero for a stencil with a collapsed wing).
struct BendContribution {
  std::array<Vector3, 4> angleGradient;  // dtheta/dx_k, 1/m, corners x0..x3
  // forceScale s (k (theta - theta0) + kd thetaDot) + correctionScale s k g . w
  double rightHandSide = 0.0;
  double matrixScale = 0.0;  // dampingScale s kd + stiffnessScale s k
};

// The contributions of stencils begin .. end-1, written to contributions[begin .. end-1], with
// the same geometry as BendEnergy::evaluate. `correction` (3n) may be empty when
// correctionScale is zero.
void evaluateBendElements(const BendEnergy& bend, const std::vector<BendConstants>& stencils,
                          Index begin, Index end, const Vector& positions, const Vector& velocities,
                          const Vector& correction, const SystemCoefficients& coefficients,
                          std::vector<BendContribution>& contributions);

}  // namespace largesteps::cloth
