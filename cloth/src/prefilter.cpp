#include "largesteps/cloth/prefilter.h"

#include <algorithm>

namespace largesteps::cloth {

void prefilterInPlace(BlockSparseMatrix& matrix, const ParticleFilter& filter,
                      const std::vector<Index>* positionOf) {
  if (filter.particles.empty()) return;
  const BlockSparsityPattern& pattern = matrix.pattern();
  // filterOfRow[row] = index into the filter, or -1 for a free particle.
  std::vector<Index> filterOfRow(pattern.rows, -1);
  for (std::size_t k = 0; k < filter.particles.size(); ++k) {
    const Index particleIndex = filter.particles[k];
    filterOfRow[positionOf != nullptr ? (*positionOf)[particleIndex] : particleIndex] =
        static_cast<Index>(k);
  }
  for (Index c = 0; c < pattern.rows; ++c) {
    if (filterOfRow[c] < 0) continue;
    const Matrix3& s = filter.filters[filterOfRow[c]];
    for (Index slot = pattern.rowStart[c]; slot < pattern.rowStart[c + 1]; ++slot) {
      const Index j = pattern.columns[slot];
      if (j == c) continue;
      matrix.block(slot) = s * Matrix3(matrix.block(slot));
      const Index transposed = pattern.findSlot(j, c);
      matrix.block(transposed) = Matrix3(matrix.block(transposed)) * s;
    }
    const Index diagonal = pattern.diagonalSlot[c];
    matrix.block(diagonal) = s * Matrix3(matrix.block(diagonal)) * s + (Matrix3::Identity() - s);
  }
  for (BlockSparseMatrix::ExtraBlock& extra : matrix.extraBlocks()) {
    if (filterOfRow[extra.row] >= 0) extra.value = filter.filters[filterOfRow[extra.row]] * extra.value;
    if (filterOfRow[extra.column] >= 0) {
      extra.value = extra.value * filter.filters[filterOfRow[extra.column]];
    }
  }
}

void prefilterMatrix(const BlockSparseMatrix& matrix, const ParticleFilter& filter,
                     BlockSparseMatrix& filtered) {
  filtered.copyFrom(matrix);
  prefilterInPlace(filtered, filter);
}

}  // namespace largesteps::cloth
