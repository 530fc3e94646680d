#pragma once
// The solver's kernel for the in-plane energies of a triangle: stretch and shear (the paper's
// section 4.2 and 4.3, stretch_energy.h and shear_energy.h) fused into one pass that writes only
// what the assembly needs. StretchEnergy::evaluate and ShearEnergy::evaluate stay as the
// readable reference, one term at a time (tests/membrane_element_test.cpp holds this kernel to
// them and to a dense eigen-decomposition).
//
// Working in F = [wu wv], every 3x3 block of the element's F-space matrix lies in the span of
// five matrices built from wu and wv alone:
//   I,  wu wu^T,  wv wv^T,  wu wv^T + wv wu^T,  wv wu^T - wu wv^T
// (stretch: I and w w^T per axis; shear: g g^T with g = (wv; wu), the swap J, and the
// projected shear's eigenvectors, which are combinations of wu + wv and wu - wv). So each
// block is five numbers, and the corner blocks G^T M_F G (G = dF/dx) come out of those numbers
// without forming a 6x6 or 9x9 matrix.
//
// The element's 9x9 matrix has rows and columns that sum to zero, as do its corner forces: the
// maps dwu/dx_k and dwv/dx_k of a triangle sum to zero, since a translation leaves F unchanged.
// Only the blocks of corners 1 and 2 are kept; corner 0's follow by sums (cornerZeroBlocks),
// each taken so that block (b, a) is the transpose of block (a, b) to the last bit.

#include <array>
#include <vector>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/membrane_response.h"
#include "largesteps/cloth/shear_energy.h"
#include "largesteps/cloth/stretch_energy.h"
#include "largesteps/cloth/system_coefficients.h"

namespace largesteps::cloth {

// A 3x3 block laid out as the block matrix stores it: 9 row-major doubles.
using RowMajorMatrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// What one triangle adds to A and b (system_coefficients.h), in corner space: blocks (a, b) of
// G^T (dampingScale D_F + stiffnessScale K_F) G, and b_a = -G_a^T (forceScale stress +
// correctionScale K_F G w), for corners a, b in 1..2.
struct TriangleContribution {
  std::array<Vector3, 2> rightHandSide;  // b of corners 1 and 2, N s with backward Euler
  // Block (a, b) couples corner a's row with corner b's column, kg with backward Euler.
  // block11 and block22 are symmetric and block21 is block12's transpose, to the last bit.
  RowMajorMatrix3 block11, block12, block21, block22;
};

// The blocks of corner 0, by the zero sums of the columns (block01, block02), the rows
// (block10, block20) and both (block00). Entry by entry, so they vectorise.
struct CornerZeroBlocks {
  RowMajorMatrix3 block00, block01, block02, block10, block20;
};

inline CornerZeroBlocks cornerZeroBlocks(const TriangleContribution& contribution) {
  const double* b11 = contribution.block11.data();
  const double* b12 = contribution.block12.data();
  const double* b21 = contribution.block21.data();
  const double* b22 = contribution.block22.data();
  CornerZeroBlocks blocks;
  double* b00 = blocks.block00.data();
  double* b01 = blocks.block01.data();
  double* b02 = blocks.block02.data();
  double* b10 = blocks.block10.data();
  double* b20 = blocks.block20.data();
  for (int k = 0; k < 9; ++k) {
    b01[k] = -(b11[k] + b21[k]);
    b02[k] = -(b12[k] + b22[k]);
    b10[k] = -(b11[k] + b12[k]);
    b20[k] = -(b21[k] + b22[k]);
    // Symmetric: (b11 + b22) is, and b12 + b21 adds the same two numbers at (i, j) and (j, i).
    b00[k] = (b11[k] + b22[k]) + (b12[k] + b21[k]);
  }
  return blocks;
}

// One triangle's contribution. `deformation` is F and its rate (force_model.h,
// triangleDeformation), `correctionU`, `correctionV` the map G w of the correction w (ignored
// when correctionScale is zero). The projected mode clamps each term's Hessian to its positive
// semidefinite part, as the reference energies do.
TriangleContribution membraneContribution(const StretchEnergy& stretch, const ShearEnergy& shear,
                                          HessianMode mode, const TriangleConstants& triangle,
                                          const TriangleDeformation& deformation,
                                          const Vector3& correctionU, const Vector3& correctionV,
                                          const SystemCoefficients& coefficients);

// The contributions of triangles begin .. end-1, written to contributions[begin .. end-1].
// `correction` (3n) may be empty when correctionScale is zero.
void evaluateMembraneElements(const StretchEnergy& stretch, const ShearEnergy& shear,
                              HessianMode mode, const std::vector<TriangleConstants>& triangles,
                              Index begin, Index end, const Vector& positions,
                              const Vector& velocities, const Vector& correction,
                              const SystemCoefficients& coefficients,
                              std::vector<TriangleContribution>& contributions);

}  // namespace largesteps::cloth
