#pragma once
// The internal forces of a cloth and how they enter the linear system.
//
// Two passes, so that each stage of the step can be timed and spread over threads without
// write conflicts:
//   evaluateElements: per triangle and per bending stencil, the element's contribution in a
//     compact form (the corner-1 and corner-2 blocks and right-hand sides of a triangle,
//     membrane_element.h; a gradient and two scalars per stencil, bend_energy.h, or for the
//     quadratic bend energy one vector for the whole cloth), written to that element's own slot
//     of ElementBuffers;
//   assembleSystem: sums the contributions into the block matrix A and the right-hand side b,
//     each thread into its own rows and in element order, so the sums come out the same on any
//     number of threads.
//
// With D = -df/dv and K = -df/dx (projected, see stretch_energy.h and shear_energy.h), A and b
// are those of system_coefficients.h.

#include <utility>
#include <vector>

#include "largesteps/cloth/bend_energy.h"
#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/material.h"
#include "largesteps/cloth/membrane_element.h"
#include "largesteps/cloth/membrane_response.h"
#include "largesteps/cloth/quadratic_bend_energy.h"
#include "largesteps/cloth/shear_energy.h"
#include "largesteps/cloth/stretch_energy.h"
#include "largesteps/cloth/system_coefficients.h"

namespace largesteps::cloth {

struct ForceModel {
  StretchEnergy stretch;
  ShearEnergy shear;
  BendModel bendModel = BendModel::Angle;
  BendEnergy bend;                    // used with BendModel::Angle
  QuadraticBendEnergy quadraticBend;  // with BendModel::Quadratic
  HessianMode hessianMode = HessianMode::PositiveSemidefinite;

  static ForceModel fromMaterial(const ClothMaterial& material);
};

// Per-element contributions, sized once per asset.
struct ElementBuffers {
  std::vector<TriangleContribution> triangles;  // membrane_element.h
  std::vector<BendContribution> bends;          // bend_energy.h, with BendModel::Angle
  // With BendModel::Quadratic: what the constant bend weights (ClothAsset::bendWeights) multiply
  // into b, forceScale k x + correctionScale k w (3n, N m s with backward Euler), and into the
  // diagonal of A's blocks, dampingScale k_d + stiffnessScale k (kg m^2); and per stencil its
  // damping times forceScale, which each corner a adds to b times K_a (N s,
  // quadraticBendDamping).
  Vector bendLoad;
  double bendMatrixScale = 0.0;
  std::vector<Vector3> bendDamping;

  void resize(const ClothAsset& asset);
};

// F = [wu wv] of one triangle (the paper's equation 9).
std::pair<Vector3, Vector3> deformationGradient(const TriangleConstants& triangle,
                                                const Vector& positions);

// F and its rate for one triangle.
TriangleDeformation triangleDeformation(const TriangleConstants& triangle, const Vector& positions,
                                        const Vector& velocities);

// `correction` is w (system_coefficients.h); pass an empty vector when correctionScale is zero.
void evaluateElements(const ClothAsset& asset, const ForceModel& model, const Vector& positions,
                      const Vector& velocities, const Vector& correction,
                      const SystemCoefficients& coefficients, ElementBuffers& buffers,
                      int threads = 1);

// Writes b (sized 3n) and, when `matrix` is not null, A. `masses` per particle (kg);
// `externalForce` (3n, N) is added to the internal forces.
void assembleSystem(const ClothAsset& asset, const ElementBuffers& buffers,
                    const SystemCoefficients& coefficients, const std::vector<double>& masses,
                    const Vector& externalForce, BlockSparseMatrix* matrix, Vector& rightHandSide,
                    int threads = 1);

// Total internal elastic energy (J), for tests and diagnostics.
double internalEnergy(const ClothAsset& asset, const ForceModel& model, const Vector& positions);

}  // namespace largesteps::cloth
