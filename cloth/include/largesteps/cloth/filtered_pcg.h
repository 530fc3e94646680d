#pragma once
// The paper's modified preconditioned conjugate gradient (its section 5.3): solves A dv = b on
// the unconstrained subspace while (I - S_i) dv_i = z_i holds exactly at every iteration,
// because every search direction is filtered and the start satisfies the constraints.
// Preconditioner: the inverses of A's 3x3 diagonal blocks (block Jacobi). Optional warm start: the
// previous step's dv, filtered, plus z (Ascher & Boxerman 2003).

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/symmetric_block_matrix.h"

namespace largesteps::cloth {

struct PcgSettings {
  // Relative tolerance on the preconditioned residual: stop when
  // r^T P^-1 r < tolerance^2 r0^T P^-1 r0, r0 = S (b - A z) the residual of the cold start
  // (the paper's criterion uses filter(b); see filtered_pcg.cpp for why r0).
  double tolerance = 1e-2;
  // A guard against a solve that will not converge, never a way to save time: reaching it is a
  // failed solve, and the step that asked for it is rejected and retried smaller.
  int maxIterations = 5000;
  // Start from the previous step's dv (filtered, plus z) instead of from z alone (the paper).
  // Off by default, by measurement: at the classic 1e-2 tolerance the warm start lets a solve
  // stop close to the previous step's dv, which behaves like an explicit extrapolation of the
  // stiff modes. The 1000x-stiff 32x32 sheet then blows up under adaptive steps (strain 128 by
  // frame 16), while from z it holds at one step per frame (README, "Warm start").
  bool warmStart = false;
};

struct PcgResult {
  int iterations = 0;
  double relativeResidual = 0.0;  // sqrt(r^T P^-1 r / d0) at the end
  bool converged = false;
};

class FilteredPcg {
 public:
  // velocityChange holds the warm start on entry and the solution on return.
  PcgResult solve(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                  const ParticleFilter& filter, const Vector& targetVelocityChange,
                  const PcgSettings& settings, Vector& velocityChange);

 private:
  void applyPreconditioner(const Vector& in, Vector& out) const;

  SymmetricBlockMatrix symmetric_;
  std::vector<Matrix3> inverseDiagonal_;
  Vector residual_, direction_, product_, preconditioned_;
};

}  // namespace largesteps::cloth
