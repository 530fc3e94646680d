#pragma once
// An aggregation multigrid cycle on the cloth's own mesh, the preconditioner of the prefiltered
// conjugate gradient (prefiltered_pcg.h). It removes much of the smooth error that block Jacobi
// leaves, so the iteration count grows far more slowly with the resolution.
//
//   Built once per pattern: levels of about 4x fewer rows (aggregation.h) down to a few dozen,
//     each numbered in the order of a colouring of its pattern, so that a Gauss-Seidel sweep
//     walks its matrix front to back (relaxing colour by colour in the caller's numbering was
//     measured 3x slower at 128x128: the rows of one colour are scattered through memory), and
//     the rows of one colour can be relaxed on any number of threads with one result.
//   Per solve (update): the finest level is the prefiltered S A S + I - S, copied into that
//     order; the coarse operators are A_c = P^T A P with P piecewise constant (sums of blocks,
//     gathered per coarse block); the smoother's diagonal blocks are inverted; the coarsest
//     level is factored densely (Cholesky).
//   Per application: one multicolour block Gauss-Seidel sweep (gauss_seidel.h) before each
//     coarse correction and one in reverse colour order after it; the coarse correction is
//     scaled and each coarse level visited `coarseVisits` times (2: a W-cycle; small levels once,
//     see revisitRows). The sweep before
//     starts from zero and reads half the blocks, and the residuals that the restriction and a
//     second visit need come from half a product with the last sweep's change. The cycle is a
//     fixed, symmetric positive definite operator, so plain PCG applies.
//
// Blocks outside the pattern (contact springs, BlockSparseMatrix::extraBlocks) are part of every
// residual and every Galerkin product, and the smoother treats them Jacobi-style: with their
// Frobenius norms added to the smoother's diagonal, M + M^T - A stays positive definite for the
// smoother M, which keeps the cycle positive definite whatever the contacts couple.
//
// What it does not do well: bending is a fourth-order operator, and a piecewise-constant coarse
// space represents smooth bending badly, so iteration counts still grow with the resolution
// (README, "Multigrid"); smoothed aggregation would fix that at a higher set-up cost.

#include <Eigen/Cholesky>
#include <memory>
#include <vector>

#include "largesteps/cloth/aggregation.h"
#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/gauss_seidel.h"

namespace largesteps::cloth {

struct MultigridSettings {
  Index coarsestRows = 32;  // a level this small is solved directly (dense Cholesky)
  int maxLevels = 10;
  // Gauss-Seidel sweeps before and after each coarse correction; at least 1 (none would leave
  // the cycle singular: the coarse correction alone has the coarse space's rank).
  int smoothingSweeps = 1;
  // Multiplies each coarse correction: piecewise-constant transfer under-corrects smooth error
  // (Vanek et al. 1996 smooth it instead; Notay 2010 over-corrects plain aggregates).
  // Kept below 2 (larger values are clamped to 1.9): with two visits the cycle stays positive
  // definite only while the scaled coarse correction does not overshoot by a factor of 2.
  double coarseCorrectionScale = 1.5;
  // Cycles on each coarse level per visit: 1 is a V-cycle, 2 a W-cycle (each coarse level is
  // solved twice as well, so the deep levels lose less of what the two-level method gains).
  int coarseVisits = 2;
  // Coarse levels of fewer rows are visited once, except the first coarse level. Off (0: every
  // coarse level is visited coarseVisits times): with small levels visited once, the scaled
  // correction compounds over the levels in the smoothest mode (a uniform translation, which a
  // pinned sheet does not have and a free one does), and at 32x32 the cycle was not positive
  // definite on a free sheet: r . B r < 0 for its gravity residual, and a dropped sheet stayed
  // in the air (the multigrid test's free-sheet section). Measured when it was on, on hanging
  // sheets (iterations over 15 solves; instructions per solve, against revisiting every
  // level): 24x24 194 against 192 and 0.94x, 64x64 239 against 248 and 0.94x.
  Index revisitRows = 0;
};

class MultigridPreconditioner {
 public:
  // Builds the levels for matrices of this pattern.
  void build(std::shared_ptr<const BlockSparsityPattern> pattern,
             const MultigridSettings& settings);
  const BlockSparsityPattern* builtFor() const { return builtFor_.get(); }
  // True when `settings` asks for other levels than those built (coarsestRows, maxLevels);
  // the cycle's own settings (sweeps, scale, visits) are taken by setCycle without a rebuild.
  bool levelsDiffer(const MultigridSettings& settings) const {
    return settings.coarsestRows != settings_.coarsestRows ||
           settings.maxLevels != settings_.maxLevels;
  }
  void setCycle(const MultigridSettings& settings) {
    settings_.smoothingSweeps = settings.smoothingSweeps;
    settings_.coarseCorrectionScale = settings.coarseCorrectionScale;
    settings_.coarseVisits = settings.coarseVisits;
    settings_.revisitRows = settings.revisitRows;
  }

  // Takes A (the caller's numbering) and the filter S, and sets the finest level to
  // S A S + I - S and every coarser one to its Galerkin product. False when a diagonal block or
  // the coarsest level is singular.
  bool update(const BlockSparseMatrix& matrix, const ParticleFilter& filter, int threads);

  // out = cycle(in), from a zero guess, in the caller's numbering. No aliasing.
  void apply(const Vector& in, Vector& out);
  // The same in the finest level's storage order (row k is the caller's row order()[k]). With
  // `residual`, also in - M out for the finest matrix M: half a product with the last backward
  // sweep's change (gauss_seidel.h), or a whole one when the finest level is solved directly.
  void applyInOrder(const Vector& in, Vector& out, Vector* residual = nullptr);
  const std::vector<Index>& order() const { return ordered_; }
  const std::vector<Index>& positionOf() const { return positionOf_; }
  // out = (S A S + I - S) in, in storage order, with the matrix the last update left.
  void multiplyFinest(const Vector& in, Vector& out) const;

  int levelCount() const { return static_cast<int>(levels_.size()); }
  Index levelRows(int level) const { return levels_[level].rows(); }
  int levelColours(int level) const {
    return static_cast<int>(levels_[level].colourStart.size()) - 1;
  }
  // Bytes of matrix values and indices one application streams (for the benchmark).
  double bytesPerApplication() const;

 private:
  // A level: its matrix and smoother (gauss_seidel.h), its vectors, and the transfer to the
  // next coarser level.
  struct Level : GaussSeidelLevel {
    // residual is the scratch of the residual before restriction; change the change of the
    // last backward sweep, from which the residual of a second visit is found;
    // revisitRightHandSide the right-hand side of that visit.
    Vector rightHandSide, solution, residual, change, revisitRightHandSide, correction;
    // Transfer to the next coarser level; unused on the coarsest.
    Aggregation aggregation;
    // Per coarse slot, the fine blocks summed into it: fineOffsets[fineSlotStart[s] ..
    // fineSlotStart[s + 1]-1] are where they start in this level's pairs (offsetOfSlot).
    std::vector<Index> fineSlotStart, fineOffsets;
  };

  // How often a visit of level l - 1 visits level l >= 1 (MultigridSettings::revisitRows).
  int visitsOf(std::size_t l) const;
  void galerkin(const Level& fine, Level& coarse);
  void cycle(std::size_t level, const Vector& rightHandSide, Vector& solution);
  // Sums the fine level's residual (fine.residual) over each aggregate.
  void restrictResidual(const Level& fine, Vector& coarseRightHandSide);

  std::shared_ptr<const BlockSparsityPattern> builtFor_;
  MultigridSettings settings_;
  int threads_ = 1;
  std::vector<Level> levels_;
  // The finest level's numbering: ordered[k] is the caller's row at position k; sourceSlot[s]
  // the caller's slot of the finest level's slot s.
  std::vector<Index> ordered_, positionOf_, sourceSlot_;
  std::vector<double> partials_;
  // The largest coarsest level factored densely: 512 rows make a 1536x1536 factor (19 MB).
  static constexpr Index kDenseCoarsestRows = 512;
  bool denseCoarsest_ = true;
  Eigen::MatrixXd coarsest_;
  Eigen::LLT<Eigen::MatrixXd> coarsestFactor_;
};

}  // namespace largesteps::cloth
