#pragma once
// Air drag and lift on every triangle against the relative wind, with a wind field that varies in
// time and space (gusts carried downwind, a little cross-wind turbulence): a flag in gusty wind.
//
// The model, per triangle with current unit normal n and current area A (both from positions),
// mean corner velocity vbar = (v0 + v1 + v2) / 3 and the wind w at its centroid:
//   relative wind   r = w(centroid, t) - vbar                              (m/s)
//   normal part     u = r . n                                              (m/s, signed)
//   drag            f_drag = 1/2 rho C_d A |u| u n                         (N)
//   lift            f_lift = 1/2 rho C_l A (u / |r|) (|r|^2 n - u r)       (N)
// Drag is the pressure on a flat plate pushed along its normal: it is zero when the wind lies in
// the plate and 1/2 rho C_d A |r|^2 when the plate faces it. Lift is the common sail form
// -1/2 rho C_l A (r . n / |r|) (n x r) x r of cloth and kite models: perpendicular to r, in the
// plane of r and n, on the side the pressure pushes, of size 1/2 rho C_l A |r|^2 sin(a) cos(a)
// with a the angle of attack (between r and the plate). It vanishes edge-on and face-on and peaks
// at 45 degrees; the drag's own cross-wind part, C_d sin^2(a) cos(a), adds to it. Each corner
// receives a third of the triangle's force, which matches the lumped masses (a third of each
// triangle's area per corner), so a flat sheet in a uniform wind accelerates as one piece.
//
// What is implicit and what explicit in the paper's step (equation 15,
// A = M - h df/dv - h^2 df/dx, b = h (f0 + h df/dx v0)):
//   - the drag's velocity Jacobian enters A. With d(|u| u)/du = 2 |u| and dvbar/dv_j = I / 3,
//       -df_i/dv_j = (1/9) rho C_d A |u| n n^T   for all corners i, j of the triangle,
//     a symmetric positive semidefinite 9x9 block (a rank-one n n^T times the all-ones 3x3), so A
//     stays symmetric positive definite. It is what keeps a light cloth in a strong wind stable
//     at one step per frame: the drag relaxes the normal velocity towards the wind's at a rate of
//     rho C_d |u| / (areal density), 216/s for a 0.1 kg/m^2 cloth facing a 15 m/s wind: 7.2
//     per step of 1/30 s, where an explicit step needs the rate times h below 2.
//   - lift is explicit (in f0 only): its velocity Jacobian is not symmetric (it turns the
//     velocity, like a gyroscopic force), so adding it would make A non-symmetric and the
//     conjugate gradient would no longer apply. Its default coefficient is small (below).
//   - the dependence on positions (through n, A and the centroid's wind) is explicit: no df/dx
//     term (through n it is not symmetric either). The wind is sampled at the step's start
//     (x0, t0). The price, measured on a 1 m x 0.6 m flag of 24 x 16 particles in a 15 m/s wind
//     with gusts (tests/aerodynamics_test.cpp): stable at 1/30 s frames, but the adaptive stepper
//     takes about 7 steps a frame and the flapping rear overshoots to 11% stretch along the wind,
//     where steps of 1 ms give 2%. A tighter StepperSettings::stretchChangeLimit trades steps for
//     strain (0.02: 7% at 12 steps a frame; 0.01: 4.5% at 17).
//
// Limits: every triangle sees the free wind, with no occlusion or wake from other triangles
// (a folded cloth's back layer is blown as hard as the front), no skin friction along the
// surface, no added mass, and constant coefficients (no dependence on Reynolds number, porosity
// or stall; a real plate's normal force grows more like sin(a) than sin^2(a) after stall).

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/force_model.h"
#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

struct AirSettings {
  // Off by default, so that a scene that does not ask for air runs exactly as before.
  bool enabled = false;
  double density = 1.2;  ///< kg/m^3; air at sea level and about 20 C
  // Normal-force coefficient of the drag (dimensionless). Handbook values for a solid square
  // plate facing the flow at high Reynolds number are about 1.1 to 1.3; woven cloth lets some
  // air through, so real fabric sits at or below this.
  double dragCoefficient = 1.2;
  // Lift coefficient (dimensionless) of the sail term: the lift coefficient of the model is
  // liftCoefficient sin(a) cos(a), 0.15 at 45 degrees. A slack, fluttering cloth holds far less
  // circulation than a rigid wing (thin-airfoil theory's 2 pi a assumes attached flow over a
  // stiff plate), and the term is explicit, so it is kept a fraction of the implicit drag: the
  // drag's damping then dominates a large step.
  double liftCoefficient = 0.3;
  Vector3 windVelocity = Vector3::Zero();  ///< m/s; the mean wind, uniform in space
  // Gusts: the wind speed along the mean direction is U (1 + gustStrength g) with g in [-1, 1]
  // a sum of waves along the wind (clamped so the speed never turns negative).
  double gustStrength = 0.0;  ///< dimensionless fraction of the mean speed U
  double gustPeriod = 3.0;    ///< s; how fast the gusts change in the frame moving with the wind
  double gustLength = 6.0;    ///< m; the longest gust wavelength along the wind
  // Cross-wind turbulence: two components across the wind, each up to turbulence U, with
  // wavelengths and periods a third to a fifth of the gusts' and varying across the wind too.
  double turbulence = 0.0;  ///< dimensionless fraction of the mean speed U
  int seed = 0;             ///< picks the phases of every wave: same seed, same field
};

// The wind (m/s) at position x (m) and time t (s). With U = |windVelocity|, d its direction and
// (e1, e2) a fixed pair of unit vectors across it, s = x . d - U t the coordinate carried with the
// mean wind (Taylor's frozen-turbulence picture) and phases p from the seed:
//   g  = sum_i a_i sin(2 pi (r_i s / L - q_i t / T) + p_i),   a = (0.5, 0.3, 0.2), |g| <= 1
//   w  = U max(0, 1 + gustStrength g) d + turbulence U (c1 e1 + c2 e2)
// with L = gustLength, T = gustPeriod, r_i and q_i fixed irrational ratios (so the sum never
// repeats), and c1, c2 in [-1, 1] sums of two shorter waves that also depend on x . e1 and
// x . e2. The minus sign before q_i t makes the crests move a little faster than the wind, so a
// fixed point sees every wave at frequency r_i U / L + q_i / T > 0 and the time average of w
// there is the mean wind (when the clamp is not reached, gustStrength <= 1). Zero mean wind gives
// zero wind. Smooth in x and t except where the clamp acts, deterministic, a handful of sines.
Vector3 windAt(const AirSettings& air, const Vector3& position, double time);

// The air force of one triangle with corners x0, x1, x2 (m) in the relative wind
// `relativeWind` = w - vbar (m/s), and the drag's damping -d f_drag / d vbar (N s/m), the
// symmetric positive semidefinite rho C_d A |u| n n^T. All zero for a degenerate triangle.
struct TriangleAirForce {
  Vector3 drag = Vector3::Zero();         // N, along the normal
  Vector3 lift = Vector3::Zero();         // N, perpendicular to the relative wind
  Matrix3 dragDamping = Matrix3::Zero();  // N s/m
};
TriangleAirForce triangleAirForce(const AirSettings& air, const Vector3& x0, const Vector3& x1,
                                  const Vector3& x2, const Vector3& relativeWind);

// Adds every triangle's air force at (positions, velocities, time) into the right-hand side,
// b += forceScale f_air, a third to each corner, and, when `matrix` is not null and
// dampingScale is not zero, A += dampingScale D_air with D_air = -df_drag/dv (the blocks above,
// into the pattern slots the triangle already owns). With SystemCoefficients::backwardEuler(h)
// this is the paper's b += h f0 and A += -h df/dv; with forcesOnly() it adds the force alone.
// Runs over the triangles in order on the calling thread (the same sums on any thread count),
// and allocates nothing.
void addAirTerms(const ClothAsset& asset, const AirSettings& air, const Vector& positions,
                 const Vector& velocities, double time, const SystemCoefficients& coefficients,
                 BlockSparseMatrix* matrix, Vector& rightHandSide);

}  // namespace largesteps::cloth
