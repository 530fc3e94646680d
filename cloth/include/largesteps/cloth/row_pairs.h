#pragma once
// The blocks of a matrix stored in colour order (multigrid_preconditioner.h), two rows at a time:
// the only copy of a multigrid level's values, which the smoother's kernels (gauss_seidel.h)
// read and the level's update writes (the prefilter, the Galerkin product). Keeping no second
// copy in the pattern's own order spares each update a pass over the finest level's blocks.
//
// Rows of one colour share no block, so a Gauss-Seidel sweep may relax two of them together.
// Stored with their blocks interleaved entry by entry (entry e of the k-th block of the first
// row, then the same entry of the second row's k-th block), the two rows' products
// sum_k A_ik x_k take one 128-bit vector operation (two doubles: SSE2, the x86-64 baseline, and
// NEON) where one row at a time takes two scalar ones. The compiler does not vectorise the
// one-row kernel usefully: its three sums live in one row and each block needs its own x.
// Measured on a 24x24 pattern, the products of all rows took 10 us paired against 15 us one
// row at a time (portable C++ with `omp simd`; SSE2 intrinsics were no faster), and a default
// solve of the 24x24 hanging sheet went from 14.6 to 11.6 million instructions. Each row's
// arithmetic is that of one row at a time, in the same order: the results are the same bits.
//
// Each row keeps its blocks in column order, split in three parts: left of the diagonal, the
// diagonal, right of it, each padded on the shorter row of the pair with zero blocks, so a
// kernel can take either off-diagonal part or the whole row of both. A padding block reads the
// x of the other row's block in the same place (a column the kernel reads anyway: 0 x never
// meets a stale or non-finite entry). A colour of odd size ends in a pair of one row.

#include <vector>

#include "largesteps/cloth/block_sparse_matrix.h"

namespace largesteps::cloth {

struct RowPairBlocks {
  struct Pair {
    Index row = 0;   // the first row; the second, if any, is row + 1
    Index rows = 0;  // 1 or 2
    // Paired slots: [begin, diagonal) left of the diagonal, diagonal, (diagonal, end) right.
    Index begin = 0, diagonal = 0, end = 0;
  };
  // A block in place: row-major, entries two doubles apart.
  using BlockMap = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>, Eigen::Unaligned,
                              Eigen::Stride<6, 2>>;
  using ConstBlockMap = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>,
                                   Eigen::Unaligned, Eigen::Stride<6, 2>>;

  std::vector<Pair> pairs;             // in storage order
  std::vector<Index> colourPairStart;  // pairs colourPairStart[c] .. [c+1]-1 hold colour c
  // (paired slots x 2) where the x of each row's block starts: 3 x its column.
  std::vector<Index> offsets;
  std::vector<Index> sourceSlots;     // (paired slots x 2) the pattern's slot, -1 for padding
  std::vector<Index> positionOfSlot;  // (pattern slots) 2 k + l for the block of row l in k
  std::vector<double> values;         // (paired slots x 18) entry e of row l at 18 k + 2 e + l

  Index pairedSlotCount() const { return static_cast<Index>(offsets.size() / 2); }
  // The pairs and their padding for this pattern, stored in colour order (colourStart as in
  // colour_order.h). Padding values are zero and stay so.
  void build(const BlockSparsityPattern& pattern, const std::vector<Index>& colourStart);
  // Where the block of the pattern's slot `slot` starts in `values`; its entries follow two
  // doubles apart.
  Index offsetOfSlot(Index slot) const {
    const Index position = positionOfSlot[slot];
    return 18 * (position / 2) + position % 2;
  }
  // The block of the pattern's slot `slot`.
  BlockMap block(Index slot) { return BlockMap(values.data() + offsetOfSlot(slot)); }
  ConstBlockMap block(Index slot) const {
    return ConstBlockMap(values.data() + offsetOfSlot(slot));
  }
  // Takes every block from `source` (9 row-major doubles per slot): the block of the pattern's
  // slot s from source slot renumbered[s], or s itself when `renumbered` is null.
  void fill(const double* source, const Index* renumbered, int threads);
};

}  // namespace largesteps::cloth
