#pragma once
// What one in-plane condition energy (stretch or shear) of one triangle returns, written against
// the deformation gradient F = [wu wv] stacked as the 6-vector (wu; wv). Working in F keeps each
// energy small: the corners enter only through the constant maps dwu/dx_k, dwv/dx_k
// (cloth_asset.h). The solver's kernel for both terms at once is membrane_element.h.

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

enum class HessianMode {
  Exact,                 // the true second derivative (minus the paper's dropped damping term)
  PositiveSemidefinite,  // projected to its positive semidefinite part (for the solver)
};

struct MembraneResponse {
  double energy = 0.0;  // J
  // dE/dF: the elastic force on corner k is -(dwu_k stress_u + dwv_k stress_v), N.
  Vector6 elasticStress = Vector6::Zero();
  // The same map applied to the paper's damping force d = -k_d dC/dx Cdot (its equation 11).
  Vector6 dampingStress = Vector6::Zero();
  // -d(elastic + damping force)/dF without the dropped non-symmetric damping term
  // -k_d dC/dx (dCdot/dx)^T (paper section 4.5), in N/m per unit F.
  Matrix6 stiffness = Matrix6::Zero();
  // -d(damping force)/dFdot = k_d a dC/dF dC/dF^T, symmetric and positive semidefinite.
  Matrix6 damping = Matrix6::Zero();

  MembraneResponse& operator+=(const MembraneResponse& other) {
    energy += other.energy;
    elasticStress += other.elasticStress;
    dampingStress += other.dampingStress;
    stiffness += other.stiffness;
    damping += other.damping;
    return *this;
  }
};

// The deformation of one triangle: F and its rate.
struct TriangleDeformation {
  Vector3 wu, wv;          // dimensionless
  Vector3 wuRate, wvRate;  // 1/s
};

}  // namespace largesteps::cloth
