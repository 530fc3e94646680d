#pragma once
// Bending as a condition linear in the positions (Bergou, Wardetzky, Harmon, Zorin and Grinspun
// 2006, "A quadratic bending model for inextensible surfaces"). For the stencil of an interior
// edge (cloth_asset.h: the edge x0 x1, the opposite corners x2 of triangle A and x3 of B),
//   C = sum_k K_k x_k  (a 3-vector, m),
//   K = (cot a1 + cot b1, cot a0 + cot b0, -(cot a0 + cot a1), -(cot b0 + cot b1)),
// with a0, a1 the rest angles of A at x0 and x1 and b0, b1 those of B. In each triangle the
// pair of cotangents puts the foot of the opposite corner's height on the edge, so C is |e|
// times the sum of the two wings' unit directions away from the edge, and it vanishes for every
// in-plane (affine) deformation of the flat rest stencil. Folded by theta about the edge with
// the wings unstretched, |C| = 2 |e| sin(theta / 2) = |e| theta (1 - theta^2 / 24 + ...).
//   E = (k / 2) w |C|^2,  w = 1 / (area A + area B)  (rest values, 1/m^2),
// so for small folds E is the paper's s (k/2) theta^2 with s = |e|^2 / (area A + area B)
// (bend_energy.h): the same k, the bending modulus in N m. E is invariant under rigid motions
// (sum K = 0, and C rotates with the cloth) and exact for any isometric bending of a flat rest
// shape, which is every cloth here (BendConstants::restAngle is zero). At large angles it is
// softer than the angle energy: 4 sin^2(theta / 2) against theta^2, 0.92 of it at 1 rad, 0.41
// folded flat.
//
// What it buys: the Hessian, -df/dx = k w K K^T (x) I3, is constant, so the stencil's blocks of A
// are multiples of the identity fixed by the rest shape (ClothAsset::bendWeights), added to the
// diagonals of the blocks without evaluating any stencil; the force is one product with those
// weights. On the cape the angle stencils cost 0.19 of a 0.83 ms step.
//
// Damping acts on the condition's magnitude, c = |C| (|e| theta for small folds, so it is the
// angle's damping of bend_energy.h): d_a = -k_d w K_a C^ (C^ . Cdot). The paper's form for the
// vector C itself (its equation 11, -k_d w K_a Cdot) would also act on a rigid rotation of a bent
// stencil (Cdot = omega x C) and give the cloth's internal forces a net torque, k_d w C x Cdot;
// the magnitude's rate vanishes under rotation and its force is parallel to C, so the torque is
// zero. Its Jacobian, -k_d w K K^T (x) C^ C^^T, is taken into A as -k_d w K K^T (x) I3, which
// bounds it from above (I3 - C^ C^^T is positive semidefinite): A stays constant in its pattern
// and positive definite, and the step damps bending no less; only b carries the exact force.

#include <array>

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

struct QuadraticBendResponse {
  Vector3 condition = Vector3::Zero();  // C, m
  double energy = 0.0;                  // J
  Vector12 force = Vector12::Zero();    // elastic plus damping force on x0..x3, N
  // -df/dx = stiffnessScale K K^T (x) I3 (exact), and the damping Jacobian A takes,
  // dampingScale K K^T (x) I3 (an upper bound of -df/dv); N/m and N s/m.
  double stiffnessScale = 0.0;
  double dampingScale = 0.0;
};

struct QuadraticBendEnergy {
  double stiffness = 0.0;           // k, N m
  double dampingCoefficient = 0.0;  // k_d, N m s

  // positions and velocities hold the corners x0..x3 stacked (12 entries); `weights` is K and
  // `scale` w of the stencil (BendConstants::curvatureWeights, curvatureScale).
  QuadraticBendResponse evaluate(const Vector12& positions, const Vector12& velocities,
                                 const std::array<double, 4>& weights, double scale) const;
};

// The damping's part of the force on corner a, per unit K_a: -(k_d w) C^ (C^ . Cdot) (N), zero
// for a flat stencil (C = 0), where the magnitude has no direction.
Vector3 quadraticBendDamping(const Vector3& condition, const Vector3& rate, double dampingScale);

// K of a stencil from the rest corners of its two triangles (m), each in its own rest plane:
// wingA = (x0, x1, x2) of triangle A and wingB = (x0, x1, x3) of B (the rest coordinates of two
// triangles need not agree along a seam; each pair of cotangents is the triangle's own).
std::array<double, 4> quadraticBendWeights(const std::array<Vector2, 3>& wingA,
                                           const std::array<Vector2, 3>& wingB);

}  // namespace largesteps::cloth
