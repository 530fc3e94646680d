#include "largesteps/cloth/symmetric_block_matrix.h"

#include <algorithm>
#include <map>

namespace largesteps::cloth {

void SymmetricBlockMatrix::assign(const BlockSparseMatrix& matrix) {
  const BlockSparsityPattern& pattern = matrix.pattern();
  rows_ = pattern.rows;
  diagonal_.resize(9 * static_cast<std::size_t>(rows_));
  // Extra blocks (contacts outside the mesh pattern) are few: merge them per row.
  std::map<std::pair<Index, Index>, Matrix3> extras;
  for (const auto& extra : matrix.extraBlocks()) {
    if (extra.row <= extra.column) {
      auto [where, inserted] = extras.try_emplace({extra.row, extra.column}, extra.value);
      if (!inserted)
        where->second += extra.value;
    }
  }
  rowStart_.assign(rows_ + 1, 0);
  columns_.clear();
  upper_.clear();
  auto extra = extras.begin();
  for (Index i = 0; i < rows_; ++i) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> diagonal(diagonal_.data() + 9 * i);
    diagonal = matrix.block(pattern.diagonalSlot[i]);
    for (Index slot = pattern.diagonalSlot[i] + 1; slot < pattern.rowStart[i + 1]; ++slot) {
      columns_.push_back(pattern.columns[slot]);
      const auto block = matrix.block(slot);
      upper_.insert(upper_.end(), block.data(), block.data() + 9);
    }
    for (; extra != extras.end() && extra->first.first == i; ++extra) {
      const Index column = extra->first.second;
      const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> value = extra->second;
      if (column == i) {
        diagonal += value;
        continue;
      }
      columns_.push_back(column);
      upper_.insert(upper_.end(), value.data(), value.data() + 9);
    }
    rowStart_[i + 1] = static_cast<Index>(columns_.size());
  }
}

double SymmetricBlockMatrix::multiply(const Vector& vector, Vector& result) const {
  const double* in = vector.data();
  double* out = result.data();
  std::fill(out, out + 3 * rows_, 0.0);
  const double* diagonal = diagonal_.data();
  const double* upper = upper_.data();
  const Index* columns = columns_.data();
  double dot = 0.0;
  for (Index i = 0; i < rows_; ++i) {
    const double* d = diagonal + 9 * i;
    const double x0 = in[3 * i], x1 = in[3 * i + 1], x2 = in[3 * i + 2];
    double sum0 = d[0] * x0 + d[1] * x1 + d[2] * x2;
    double sum1 = d[3] * x0 + d[4] * x1 + d[5] * x2;
    double sum2 = d[6] * x0 + d[7] * x1 + d[8] * x2;
    for (Index slot = rowStart_[i]; slot < rowStart_[i + 1]; ++slot) {
      const double* a = upper + 9 * slot;
      const Index j = columns[slot];
      const double* xj = in + 3 * j;
      sum0 += a[0] * xj[0] + a[1] * xj[1] + a[2] * xj[2];
      sum1 += a[3] * xj[0] + a[4] * xj[1] + a[5] * xj[2];
      sum2 += a[6] * xj[0] + a[7] * xj[1] + a[8] * xj[2];
      // The lower block (j, i) is the transpose of this one.
      double* yj = out + 3 * j;
      yj[0] += a[0] * x0 + a[3] * x1 + a[6] * x2;
      yj[1] += a[1] * x0 + a[4] * x1 + a[7] * x2;
      yj[2] += a[2] * x0 + a[5] * x1 + a[8] * x2;
    }
    // Rows above i have already added their transposed blocks into out[i].
    out[3 * i] += sum0;
    out[3 * i + 1] += sum1;
    out[3 * i + 2] += sum2;
    dot += x0 * out[3 * i] + x1 * out[3 * i + 1] + x2 * out[3 * i + 2];
  }
  return dot;
}

}  // namespace largesteps::cloth
