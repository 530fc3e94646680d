#pragma once
// The default linear solver of a step: preconditioned conjugate gradient on the prefiltered
// system of Ascher & Boxerman (2003),
//   (S A S + I - S) y = S (b - A z),   dv = y + z,
// which is symmetric positive definite and holds the constraints exactly: every iterate stays
// in the range of S (the preconditioner's output is filtered), so (I - S) dv = z to round-off,
// as in the paper's modified PCG. Being an ordinary SPD system, it takes any SPD preconditioner;
// this one uses the aggregation multigrid W-cycle (multigrid_preconditioner.h) built on it.
//
// Every pass over rows runs on up to `threads` threads with the same result for any count
// (parallel.h). All buffers are sized on the first solve for an asset; later solves allocate
// nothing unless contact blocks grow beyond any earlier step's.

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/multigrid_preconditioner.h"
#include "largesteps/cloth/solver_settings.h"

namespace largesteps::cloth {

class PrefilteredPcg {
 public:
  // velocityChange holds the warm start on entry (used when settings.warmStart) and the
  // solution on return. `masses` (kg per particle) weigh the EnergyError rule's mass norm;
  // null means 1 kg each.
  PcgResult solve(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                  const ParticleFilter& filter, const Vector& targetVelocityChange,
                  const PcgSettings& settings, int threads, Vector& velocityChange,
                  const std::vector<double>* masses = nullptr);

  // Builds the multigrid hierarchy of `matrix`'s pattern and sizes the scratch now (solve does
  // it on its first call otherwise, and again when the pattern or the levels change).
  void prepare(const BlockSparseMatrix& matrix, const MultigridSettings& settings);

  const MultigridPreconditioner& multigrid() const { return multigrid_; }
  // Bytes of matrix data one iteration streams: one W-cycle and the half product that gives
  // M s from it (for the benchmark's bandwidth figure).
  double bytesPerIteration() const;

 private:
  // preconditioned_ = S cycle(residual_), and cycleResidual_ = residual_ - M cycle(residual_).
  void precondition();
  // productOfPreconditioned_ = M preconditioned_ from the cycle's residual; returns
  // rho = residual_ . preconditioned_.
  double productOfPreconditioned();

  MultigridPreconditioner multigrid_;
  // In the multigrid's storage order: c = S (b - A z), z, the masses and S.
  Vector rightHandSide_, target_;
  std::vector<double> masses_;
  ParticleFilter storedFilter_;
  // r, p, q = M p, s, y, r - M x for the cycle's output x, and M s.
  Vector residual_, direction_, product_, preconditioned_, solution_, cycleResidual_,
      productOfPreconditioned_;
  std::vector<double> partials_;
  std::vector<Index> support_;  // the particles where z is not zero
  std::vector<char> inSupport_;
  int threads_ = 1;
};

}  // namespace largesteps::cloth
