#pragma once
// A symmetric sparse matrix of 3x3 blocks, the A of A dv = b (the paper's equation 15).
// The sparsity pattern is built once from the cloth's topology and shared; values are refilled
// every step. Entries outside the pattern (contact springs between particles that share no
// element, added by collision back ends) go into a short list of extra blocks that is cleared
// with the values, so the pattern never has to be rebuilt.

#include <memory>
#include <utility>
#include <vector>

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

// Compressed-row pattern of blocks: row i owns slots rowStart[i] .. rowStart[i+1]-1, with their
// column indices sorted ascending. Every row holds its diagonal block.
struct BlockSparsityPattern {
  Index rows = 0;
  std::vector<Index> rowStart;      // (rows + 1)
  std::vector<Index> columns;       // (slots)
  std::vector<Index> diagonalSlot;  // (rows)

  // Builds the pattern holding the diagonal and both (i, j) and (j, i) for every listed pair.
  static BlockSparsityPattern fromPairs(Index rows,
                                        const std::vector<std::pair<Index, Index>>& pairs);
  Index slotCount() const { return static_cast<Index>(columns.size()); }
  // The slot of block (row, column); -1 when the pattern has no such block.
  Index findSlot(Index row, Index column) const;
};

class BlockSparseMatrix {
 public:
  struct ExtraBlock {
    Index row;
    Index column;
    Matrix3 value;
  };

  BlockSparseMatrix() = default;
  explicit BlockSparseMatrix(std::shared_ptr<const BlockSparsityPattern> pattern);

  const BlockSparsityPattern& pattern() const { return *pattern_; }
  const std::shared_ptr<const BlockSparsityPattern>& sharedPattern() const { return pattern_; }
  Index rows() const { return pattern_->rows; }

  // Zeroes every value and drops the extra blocks; the pattern stays.
  void setZero();

  // Block at a slot, stored row-major as 9 contiguous doubles.
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> block(Index slot) {
    return Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(values_.data() + 9 * slot);
  }
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> block(Index slot) const {
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(values_.data() +
                                                                          9 * slot);
  }
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> diagonalBlock(Index row) const {
    return block(pattern_->diagonalSlot[row]);
  }

  // Adds a block outside the pattern (or inside it: then it is simply accumulated). The caller
  // adds (j, i) = value^T as well to keep the matrix symmetric.
  void addExtraBlock(Index row, Index column, const Matrix3& value);
  // Sums the extra blocks that share a (row, column) into one and sorts them by row, so a
  // product reads each once, in order. Contact springs give many duplicates (a particle pair
  // shared by neighbouring vertex-triangle and edge-edge pairs), and a coarse level of the
  // multigrid maps many fine pairs onto one: without this the coarse levels of a W-cycle kept
  // every fine extra block, and the solve of a folded 64x64 sheet cost 3.4 times as much.
  void mergeExtraBlocks();
  const std::vector<ExtraBlock>& extraBlocks() const { return extraBlocks_; }
  std::vector<ExtraBlock>& extraBlocks() { return extraBlocks_; }

  // The values of every slot, 9 row-major doubles each, for the solver kernels.
  double* values() { return values_.data(); }
  const double* values() const { return values_.data(); }

  // result = this * vector. `result` must not alias `vector`.
  void multiply(const Vector& vector, Vector& result) const;
  // The same on up to `threads` threads, returning vector . result; `partials` is scratch for
  // the thread-count-independent sum (parallel.h).
  double multiplyAndDot(const Vector& vector, Vector& result, int threads,
                        std::vector<double>& partials) const;

  // result = this * vector for a vector that is zero outside the particles `support` (each
  // listed once): the columns of the support alone, so a handful of pinned particles costs a
  // handful of columns. `inSupport` is scratch (one flag per row).
  void multiplySupported(const Vector& vector, const std::vector<Index>& support,
                         std::vector<char>& inSupport, Vector& result) const;

  // The block (row, column) whether in the pattern, extra or absent (zero); for tests and tools.
  Matrix3 blockAt(Index row, Index column) const;
  // Dense copy, for tests on small systems.
  Eigen::MatrixXd toDense() const;

 private:
  std::shared_ptr<const BlockSparsityPattern> pattern_;
  std::vector<double> values_;  // (slots x 9)
  std::vector<ExtraBlock> extraBlocks_;
};

// Sums the blocks that share a (row, column) into one and sorts them by row
// (BlockSparseMatrix::mergeExtraBlocks, for lists kept apart from a matrix).
void mergeExtraBlocks(std::vector<BlockSparseMatrix::ExtraBlock>& blocks);

}  // namespace largesteps::cloth
