#pragma once
// The scales with which the element kernels (membrane_element.h, bend_energy.h) and the assembly
// (force_model.h) combine the mass matrix M, the damping matrix D = -df/dv and the stiffness
// matrix K = -df/dx into A and b:
//   A = massScale M + dampingScale D + stiffnessScale K
//   b = forceScale (f_internal + f_external) - correctionScale K w
// Linearised backward Euler (the paper's equation 15 with the y term of equation 18) uses
// (1, h, h^2, h, h) with w = h v0 + y:  A = M + h D + h^2 K,  b = h (f0 - K (h v0 + y)).

namespace largesteps::cloth {

struct SystemCoefficients {
  double massScale = 0.0;
  double dampingScale = 0.0;
  double stiffnessScale = 0.0;
  double forceScale = 1.0;
  double correctionScale = 0.0;

  static SystemCoefficients backwardEuler(double stepSize) {
    return {1.0, stepSize, stepSize * stepSize, stepSize, stepSize};
  }
  static SystemCoefficients forcesOnly() { return {0.0, 0.0, 0.0, 1.0, 0.0}; }
};

}  // namespace largesteps::cloth
