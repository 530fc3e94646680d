#pragma once
// The paper's modified preconditioned conjugate gradient (its section 5.3): solves A dv = b on
// the unconstrained subspace while (I - S_i) dv_i = z_i holds exactly at every iteration,
// because every search direction is filtered and the start satisfies the constraints.
// Preconditioner: the inverses of A's 3x3 diagonal blocks (block Jacobi). Optional warm start: the
// previous step's dv, filtered, plus z (Ascher & Boxerman 2003). Kept as the reference that
// `largesteps bench` compares the multigrid solver against; `settings.preconditioner` is not
// read here, the stopping rule and tolerance are.

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/solver_settings.h"
#include "largesteps/cloth/symmetric_block_matrix.h"

namespace largesteps::cloth {

class FilteredPcg {
 public:
  // velocityChange holds the warm start on entry and the solution on return. `masses` (kg
  // per particle) weigh the EnergyError rule's mass norm; null means 1 kg each.
  PcgResult solve(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                  const ParticleFilter& filter, const Vector& targetVelocityChange,
                  const PcgSettings& settings, Vector& velocityChange,
                  const std::vector<double>* masses = nullptr);

 private:
  void applyPreconditioner(const Vector& in, Vector& out) const;

  SymmetricBlockMatrix symmetric_;
  std::vector<Matrix3> inverseDiagonal_;
  Vector residual_, direction_, product_, preconditioned_;
};

}  // namespace largesteps::cloth
