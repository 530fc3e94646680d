#include "largesteps/cloth/block_sparse_matrix.h"

#include <algorithm>

#include "largesteps/cloth/parallel.h"

namespace largesteps::cloth {

BlockSparsityPattern BlockSparsityPattern::fromPairs(
    Index rows, const std::vector<std::pair<Index, Index>>& pairs) {
  std::vector<std::vector<Index>> columnsOfRow(rows);
  for (Index i = 0; i < rows; ++i)
    columnsOfRow[i].push_back(i);
  for (const auto& [a, b] : pairs) {
    columnsOfRow[a].push_back(b);
    columnsOfRow[b].push_back(a);
  }
  BlockSparsityPattern pattern;
  pattern.rows = rows;
  pattern.rowStart.assign(rows + 1, 0);
  pattern.diagonalSlot.assign(rows, -1);
  for (Index i = 0; i < rows; ++i) {
    auto& columns = columnsOfRow[i];
    std::sort(columns.begin(), columns.end());
    columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
    pattern.rowStart[i + 1] = pattern.rowStart[i] + static_cast<Index>(columns.size());
    for (Index column : columns) {
      if (column == i)
        pattern.diagonalSlot[i] = static_cast<Index>(pattern.columns.size());
      pattern.columns.push_back(column);
    }
  }
  return pattern;
}

Index BlockSparsityPattern::findSlot(Index row, Index column) const {
  const auto begin = columns.begin() + rowStart[row];
  const auto end = columns.begin() + rowStart[row + 1];
  const auto found = std::lower_bound(begin, end, column);
  if (found == end || *found != column)
    return -1;
  return static_cast<Index>(found - columns.begin());
}

BlockSparseMatrix::BlockSparseMatrix(std::shared_ptr<const BlockSparsityPattern> pattern)
    : pattern_(std::move(pattern)), values_(9 * pattern_->columns.size(), 0.0) {}

void BlockSparseMatrix::setZero() {
  std::fill(values_.begin(), values_.end(), 0.0);
  extraBlocks_.clear();
}

void BlockSparseMatrix::addExtraBlock(Index row, Index column, const Matrix3& value) {
  const Index slot = pattern_->findSlot(row, column);
  if (slot >= 0) {
    block(slot) += value;
  } else {
    extraBlocks_.push_back({row, column, value});
  }
}

void BlockSparseMatrix::mergeExtraBlocks() {
  cloth::mergeExtraBlocks(extraBlocks_);
}

void mergeExtraBlocks(std::vector<BlockSparseMatrix::ExtraBlock>& blocks) {
  using ExtraBlock = BlockSparseMatrix::ExtraBlock;
  // The order within a (row, column) is std::sort's, the same for the same input: the sums are
  // reproducible bit for bit.
  std::sort(blocks.begin(), blocks.end(), [](const ExtraBlock& a, const ExtraBlock& b) {
    return a.row != b.row ? a.row < b.row : a.column < b.column;
  });
  std::size_t kept = 0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    if (kept > 0 && blocks[kept - 1].row == blocks[k].row &&
        blocks[kept - 1].column == blocks[k].column) {
      blocks[kept - 1].value += blocks[k].value;
    } else {
      blocks[kept++] = blocks[k];
    }
  }
  blocks.resize(kept);
}

namespace {

// Rows [begin, end) of the pattern part of result = A vector; returns their share of
// vector . result.
double multiplyRows(const BlockSparsityPattern& pattern, const double* values, const double* in,
                    double* out, Index begin, Index end) {
  const Index* rowStart = pattern.rowStart.data();
  const Index* columns = pattern.columns.data();
  double dot = 0.0;
  for (Index i = begin; i < end; ++i) {
    double sum0 = 0.0, sum1 = 0.0, sum2 = 0.0;
    for (Index slot = rowStart[i]; slot < rowStart[i + 1]; ++slot) {
      const double* a = values + 9 * slot;
      const double* x = in + 3 * columns[slot];
      sum0 += a[0] * x[0] + a[1] * x[1] + a[2] * x[2];
      sum1 += a[3] * x[0] + a[4] * x[1] + a[5] * x[2];
      sum2 += a[6] * x[0] + a[7] * x[1] + a[8] * x[2];
    }
    out[3 * i] = sum0;
    out[3 * i + 1] = sum1;
    out[3 * i + 2] = sum2;
    dot += in[3 * i] * sum0 + in[3 * i + 1] * sum1 + in[3 * i + 2] * sum2;
  }
  return dot;
}

}  // namespace

double BlockSparseMatrix::multiplyAndDot(const Vector& vector, Vector& result, int threads,
                                         std::vector<double>& partials) const {
  const double* in = vector.data();
  double* out = result.data();
  double dot = parallelSum(threads, pattern_->rows, partials, [&](Index begin, Index end) {
    return multiplyRows(*pattern_, values_.data(), in, out, begin, end);
  });
  for (const ExtraBlock& extra : extraBlocks_) {
    const Vector3 product = extra.value * vector.segment<3>(3 * extra.column);
    result.segment<3>(3 * extra.row) += product;
    dot += vector.segment<3>(3 * extra.row).dot(product);
  }
  return dot;
}

void BlockSparseMatrix::multiply(const Vector& vector, Vector& result) const {
  multiplyRows(*pattern_, values_.data(), vector.data(), result.data(), 0, pattern_->rows);
  for (const ExtraBlock& extra : extraBlocks_) {
    result.segment<3>(3 * extra.row) += extra.value * vector.segment<3>(3 * extra.column);
  }
}

void BlockSparseMatrix::multiplySupported(const Vector& vector, const std::vector<Index>& support,
                                          std::vector<char>& inSupport, Vector& result) const {
  result.setZero();
  // The pattern is symmetric: the rows with a block in column j are the columns of row j.
  for (const Index j : support) {
    const Vector3 value = vector.segment<3>(3 * j);
    for (Index slot = pattern_->rowStart[j]; slot < pattern_->rowStart[j + 1]; ++slot) {
      const Index i = pattern_->columns[slot];
      result.segment<3>(3 * i) += block(pattern_->findSlot(i, j)) * value;
    }
  }
  if (extraBlocks_.empty())
    return;
  inSupport.assign(pattern_->rows, 0);
  for (const Index j : support)
    inSupport[j] = 1;
  for (const ExtraBlock& extra : extraBlocks_) {
    if (inSupport[extra.column])
      result.segment<3>(3 * extra.row) += extra.value * vector.segment<3>(3 * extra.column);
  }
}

Matrix3 BlockSparseMatrix::blockAt(Index row, Index column) const {
  Matrix3 sum = Matrix3::Zero();
  const Index slot = pattern_->findSlot(row, column);
  if (slot >= 0)
    sum += block(slot);
  for (const ExtraBlock& extra : extraBlocks_) {
    if (extra.row == row && extra.column == column)
      sum += extra.value;
  }
  return sum;
}

Eigen::MatrixXd BlockSparseMatrix::toDense() const {
  const Index n = pattern_->rows;
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (Index i = 0; i < n; ++i) {
    for (Index slot = pattern_->rowStart[i]; slot < pattern_->rowStart[i + 1]; ++slot) {
      dense.block<3, 3>(3 * i, 3 * pattern_->columns[slot]) += block(slot);
    }
  }
  for (const ExtraBlock& extra : extraBlocks_) {
    dense.block<3, 3>(3 * extra.row, 3 * extra.column) += extra.value;
  }
  return dense;
}

}  // namespace largesteps::cloth
