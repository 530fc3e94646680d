#pragma once
// The paper's stretch condition (its equation 10), made area-consistent:
//   C = (|wu| - bu, |wv| - bv),  E = a (k/2) C^T C,  a = rest area.
// The paper scales C by a, which makes E grow with area squared and the cloth stiffer as the
// mesh is refined; an energy per unit rest area keeps k (N/m) the same at every resolution.
//
// Per direction w (wu or wv), with unit w^ = w/|w|:
//   dC/dw = w^,   d2C/dw2 = (I - w^ w^T)/|w|,
//   stiffness = a [ k w^ w^T + (k C + k_d Cdot) (I - w^ w^T)/|w| ].
// The second term is negative under compression (|w| < b) or fast shortening: the projected
// mode clamps its coefficient at zero, which is the exact positive semidefinite projection
// because w^ w^T and (I - w^ w^T) are orthogonal projectors. This is the reference, one term at
// a time; the solver's kernel (membrane_element.h) fuses stretch and shear.

#include "largesteps/cloth/membrane_response.h"

namespace largesteps::cloth {

struct StretchEnergy {
  double stiffness;           // k, N/m
  double dampingCoefficient;  // k_d, N s/m
  double restU = 1.0;         // bu
  double restV = 1.0;         // bv

  MembraneResponse evaluate(const TriangleDeformation& deformation, double restArea,
                            HessianMode mode) const;
};

}  // namespace largesteps::cloth
