#pragma once
// The paper's shear condition (its section 4.3), area-consistent like stretch:
//   C = wu . wv,  E = a (k/2) C^2.
// dC/dF = g = (wv; wu) and d2C/dF2 = J = [[0, I], [I, 0]], so
//   stiffness = a [ k g g^T + sigma J ],  sigma = k C + k_d Cdot,
// which is indefinite whenever the triangle is sheared (Kim 2020, "A Finite Element Formulation
// of Baraff-Witkin Cloth"). The projection is closed form: J has eigenvalue +1 on the vectors
// (e, e)/sqrt2 and -1 on (e, -e)/sqrt2; in that basis the matrix splits into sigma on two
// directions, -sigma on two more, and a 2x2 block on the plane that holds g. Negative
// eigenvalues of each part are set to zero (shear_energy.cpp, with an eigen-solver for the 2x2
// block). This is the reference, one term at a time; the solver's kernel (membrane_element.h)
// fuses stretch and shear and takes the 2x2 block's eigenvalues in closed form.

#include "largesteps/cloth/membrane_response.h"

namespace largesteps::cloth {

struct ShearEnergy {
  double stiffness;           // k, N/m
  double dampingCoefficient;  // k_d, N s/m

  MembraneResponse evaluate(const TriangleDeformation& deformation, double restArea,
                            HessianMode mode) const;
};

}  // namespace largesteps::cloth
