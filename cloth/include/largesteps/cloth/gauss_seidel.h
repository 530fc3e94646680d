#pragma once
// The smoother of the multigrid cycle (multigrid_preconditioner.h): multicolour block
// Gauss-Seidel on a matrix stored in colour order, and the residuals its sweeps leave.
//
// Stored in colour order, the rows of colour c are the contiguous run colourStart[c] ..
// colourStart[c+1]-1, and rows of one colour share no block. So in row i the blocks left of the
// diagonal (columns j < i, the strictly lower part L) belong to earlier colours and those right
// of it (the strictly upper part U) to later ones. Two consequences save work:
//   - A forward sweep from x = 0 sees only earlier colours' new values: x_i = D'^-1 (b - L x)_i,
//     half the blocks of a full sweep, and no zeroing of x beforehand.
//   - After a sweep that changed x by delta the residual is known from half a product. A forward
//     sweep sets D' delta_i = (b - E x_old - L x_new - D x_old - U x_old)_i, so
//       b - A x_new = (D' - D) delta - U delta - E delta,
//     and after a backward sweep the same with L in place of U.
// D' = D + shift I is the smoother's diagonal: shift_i sums the Frobenius norms of row i's extra
// blocks E (contact springs off the pattern), which the sweep treats Jacobi-style, from the old
// x; with the shift, M + M^T - A stays positive definite for the smoother M, and the cycle stays
// symmetric positive definite whatever the contacts couple.

#include <memory>
#include <vector>

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/row_pairs.h"

namespace largesteps::cloth {

struct GaussSeidelLevel {
  std::shared_ptr<const BlockSparsityPattern> pattern;  // in colour order
  std::vector<Index> colourStart;  // rows colourStart[c] .. colourStart[c+1]-1 have colour c
  RowPairBlocks pairs;             // the pattern's blocks, two rows at a time
  // Blocks off the pattern, at most one per (row, column), sorted by row (BlockSparseMatrix).
  std::vector<BlockSparseMatrix::ExtraBlock> extraBlocks;
  std::vector<double> shift;  // (rows) the diagonal shift of D' = D + shift I
  // (pairs x 18) D'_i^-1 of the rows of each pair, interleaved like the pairs' blocks.
  std::vector<double> inverse;
  Vector extraProduct;  // scratch: E x_old, for a sweep that starts from x != 0

  Index rows() const { return pattern->rows; }
  // Pairs the rows of `pattern` by colourStart and sizes the smoother's arrays.
  void resize();
  // Recomputes shift and inverse from the pairs' diagonal blocks and the extra blocks; false
  // when some D'_i is singular.
  bool update(int threads, std::vector<double>& partials);
};

// out = A x, the pattern's blocks and the extra ones.
void multiply(const GaussSeidelLevel& level, const Vector& x, Vector& out, int threads);

// x = the forward sweep from x = 0, colour by colour: x_i = D'^-1 (b - L x)_i. The extra blocks
// see x_old = 0 and drop out. Writes every entry of x; the change of x is x itself.
void forwardSweepFromZero(const GaussSeidelLevel& level, const Vector& rightHandSide,
                          Vector& solution, int threads);

// One sweep from the current x, forward or in reverse colour order:
// x_i += D'^-1 (b - E x_old - A x)_i, with the rows already relaxed at their new values.
// `change` receives the change of x (every entry written).
void sweep(GaussSeidelLevel& level, const Vector& rightHandSide, Vector& solution, Vector& change,
           bool forward, int threads);

// b - A x after a forward sweep (or forwardSweepFromZero, with change = x) that changed x by
// `change`: shift change - U change - E change.
void residualAfterForwardSweep(const GaussSeidelLevel& level, const Vector& change,
                               Vector& residual, int threads);
// The same after a backward sweep: shift change - L change - E change.
void residualAfterBackwardSweep(const GaussSeidelLevel& level, const Vector& change,
                                Vector& residual, int threads);

}  // namespace largesteps::cloth
