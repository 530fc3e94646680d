#pragma once
// Strain limiting: after a step, no triangle keeps a stretch |wu| or |wv| (the paper's
// equation 9, the quantities of its stretch condition, equation 10) outside
// [(1 - maxCompression), (1 + maxStretch)] times its rest length. What lies outside is removed
// by moving the triangles' corners, and the velocities get the same displacement over the step
// (Provot 1995, "Deformation constraints in a mass-spring model to describe rigid cloth
// behavior"; Thomaszewski, Pabst and Strasser 2009, "Continuum-based strain limiting", on the
// same deformation gradient; game engines' cloth has the same pair of bounds, a stretch and a
// compression limit). It is what lets a large implicit step stand where the adaptive stepper
// would otherwise halve it: the spikes of an impact (the rim of a drape, a leg striking a cape)
// are taken out for a few sweeps over the triangles instead of a re-solve.
//
// Each direction outside its bounds is the convex constraint |w| <= upper (or the reverse for
// compression), projected in over-relaxed Gauss-Seidel sweeps (forward, then backward, so that a
// correction travels both ways through the mesh). A projection moves corner k by
//   dx_k = -lambda W_k dw_k w^,    lambda = (|w| - target) / (w^ . sum_k dw_k^2 W_k w^),
// where the target is the bound, or a little past it (StrainLimitSettings::relaxation), and the
// generalised inverse masses W_k = S_k / m_k: S_k is the particle's filter (constraints.h), so a
// pinned particle (S = 0) never moves, a contact (sticking or not) only slides over the surface,
// and a free one takes 1/m_k of the share. For free corners and a target at the bound this is
// the exact mass-weighted projection onto the constraint (w moves along w^ only).
//
// A contact on a body the cloth pushes is moved like a free particle, and the body follows
// what its contacts were moved into it (ContactStage::accept): a sheet too soft to carry a
// heavy body within its bounds carries it as if inextensible. Held along the normal, the
// contacts made the body infinitely heavy, and a 50 kg ball fell through the hammock. With the
// body's mass in the weights instead, a contact carrying a share of 50 kg would move some 10^4
// times less per projection than a free particle (an estimate, not tried), too slow for the
// sweeps.
//
// Momentum: sum_k dw_k = 0, so no projection moves the centre of mass, and a cloth's linear
// momentum is kept exactly. Each projection is also free of torque about the positions it
// sees, but the velocity correction dx / h does change the angular momentum of a spinning cloth
// a little (by -lambda w^ x dw/dt per projection). For a cloth without constraints, where
// nothing outside can have caused it, that change is taken out again by the rigid rotation of
// least kinetic energy that carries it (the correction projected, in the mass metric, off the
// rigid rotations), so a free cloth keeps its linear and angular momentum exactly. With pins or
// contacts, the constraints exchange momentum with the world anyway.
//
// Each triangle is limited on its own: a cloth stretched far beyond the bound as a whole (a
// sheet pulled to 60%) needs many sweeps to come back, since a correction travels a few
// triangles per sweep, and meanwhile the corrections pile up where constraints fight (next to
// pins), so the largest strain can grow. The implicit step's own stiffness is what removes such
// global stretch, and the limiter the local spikes that remain. So the limiter keeps its work
// only when it brought every triangle within the bounds; otherwise it leaves the candidate as
// the step gave it (StrainLimitResult::reverted), for the stepper to judge and halve.
// Everything runs on the calling thread in a fixed order, so results do not depend on threads.

#include <vector>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/cloth_state.h"
#include "largesteps/cloth/constraints.h"

namespace largesteps::cloth {

// The bounds of a material (ClothMaterial::maxStretch, maxCompression): dimensionless strains
// |w| / rest - 1; 0 turns a side off.
struct StrainBounds {
  double maxStretch = 0.0;
  double maxCompression = 0.0;
  bool active() const { return maxStretch > 0.0 || maxCompression > 0.0; }
};

// How hard the limiter works.
struct StrainLimitSettings {
  // Sweeps stop once no direction is more than this outside its bounds (dimensionless, relative
  // to the rest length), or after maxSweeps.
  double tolerance = 1e-3;
  int maxSweeps = 40;
  // Each projection goes past its bound by (relaxation - 1) of the excess (never past the rest
  // length). Measured on a cone of 28% stretch, 8 triangles across, in a 16x16 and a 32x32
  // sheet: 1 took 30 and 124 sweeps, 1.5 took 10 and 55, 1.7 took 9 and 36, 1.9 took 8 and 25.
  double relaxation = 1.8;
};

struct StrainLimitResult {
  int sweeps = 0;             // Gauss-Seidel sweeps run (0: nothing was outside the bounds)
  int limitedDirections = 0;  // directions outside the bounds when the limiter was called
  double strainBefore = 0.0;  // largest | |w| / rest - 1 | before the sweeps
  double strainAfter = 0.0;   // and after them
  double largestMove = 0.0;   // m, the largest distance a particle was moved
  bool reverted = false;  // the sweeps did not reach the bounds: the candidate was left as it was
};

class StrainLimiter {
 public:
  // Limits `candidate` (positions and velocities) after a step of `stepSize` s.
  // `constraints` are the attempt's: the user's, then from `firstContact` on the contacts', whose
  // axis is the obstacle's normal (contact_stage.h) and which hold only along it here.
  // `masses` in kg per particle; restU and restV the rest length factors bu, bv of the stretch
  // condition.
  // `freeContacts` (null: none): per contact constraint, 1 where the contact lies on a body
  // the cloth pushes, whose particle the limiter moves like a free one (the body follows it,
  // ContactStage::accept). `moves` (null: not wanted; else 3n): what it moved each particle by
  // (m) is added to it.
  StrainLimitResult apply(const ClothAsset& asset, const std::vector<double>& masses,
                          const std::vector<ParticleConstraint>& constraints,
                          std::size_t firstContact, const std::vector<char>* freeContacts,
                          const StrainBounds& bounds, const StrainLimitSettings& settings,
                          double restU, double restV, double stepSize, ClothState& candidate,
                          Vector* moves = nullptr);

 private:
  void keepAngularMomentum(const std::vector<double>& masses, double stepSize,
                           ClothState& candidate) const;

  // Per particle: whether it is constrained, its filter S if so, and its inverse mass.
  std::vector<char> constrained_;
  std::vector<Matrix3> filter_;
  std::vector<double> inverseMass_;
  // Particles moved in this sweep and the last: only their triangles are visited again.
  std::vector<char> moved_, movedBefore_;
  Vector before_;
};

}  // namespace largesteps::cloth
