#pragma once
// The solver's copy of A: its diagonal blocks and the blocks above the diagonal only. A is
// symmetric (every force Jacobian we keep is, see force_model.h), so this halves the bytes each
// conjugate-gradient iteration streams through memory, which is what an iteration costs on a
// cloth-sized system (the matrix no longer fits in cache from 64x64 particles on).

#include <vector>

#include "largesteps/cloth/block_sparse_matrix.h"

namespace largesteps::cloth {

class SymmetricBlockMatrix {
 public:
  // Copies the diagonal and upper blocks of `matrix`, extra blocks included (summed with their
  // transposes' partners as the full matrix holds them: only (i, j) with i < j are taken).
  void assign(const BlockSparseMatrix& matrix);

  Index rows() const { return rows_; }
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> diagonalBlock(Index row) const {
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(diagonal_.data() +
                                                                          9 * row);
  }

  // result = A vector; returns vector . result (one pass for both). No aliasing.
  double multiply(const Vector& vector, Vector& result) const;

 private:
  Index rows_ = 0;
  std::vector<Index> rowStart_;   // (rows + 1) into the upper blocks
  std::vector<Index> columns_;    // (upper blocks)
  std::vector<double> upper_;     // (upper blocks x 9), row-major
  std::vector<double> diagonal_;  // (rows x 9), row-major
};

}  // namespace largesteps::cloth
