#include "largesteps/cloth/prefilter.h"

#include <algorithm>

namespace largesteps::cloth {

void prefilterInPlace(const BlockSparsityPattern& pattern, RowPairBlocks& blocks,
                      std::vector<BlockSparseMatrix::ExtraBlock>& extraBlocks,
                      const ParticleFilter& filter, const std::vector<Index>* positionOf) {
  if (filter.particles.empty())
    return;
  // (row in the matrix, index into the filter) of each constrained particle, sorted by row.
  // Kept between calls so that a step allocates nothing once the constraint count is stable.
  thread_local std::vector<std::pair<Index, Index>> constrained;
  constrained.clear();
  for (std::size_t k = 0; k < filter.particles.size(); ++k) {
    const Index particleIndex = filter.particles[k];
    constrained.emplace_back(positionOf != nullptr ? (*positionOf)[particleIndex] : particleIndex,
                             static_cast<Index>(k));
  }
  std::sort(constrained.begin(), constrained.end());
  const auto filterOf = [&](Index row) -> const Matrix3* {
    const auto found =
        std::lower_bound(constrained.begin(), constrained.end(), std::pair<Index, Index>(row, -1));
    if (found == constrained.end() || found->first != row)
      return nullptr;
    return &filter.filters[found->second];
  };
  for (const auto& [c, k] : constrained) {
    const Matrix3& s = filter.filters[k];
    for (Index slot = pattern.rowStart[c]; slot < pattern.rowStart[c + 1]; ++slot) {
      const Index j = pattern.columns[slot];
      if (j == c)
        continue;
      blocks.block(slot) = s * Matrix3(blocks.block(slot));
      const Index transposed = pattern.findSlot(j, c);
      blocks.block(transposed) = Matrix3(blocks.block(transposed)) * s;
    }
    const Index diagonal = pattern.diagonalSlot[c];
    blocks.block(diagonal) = s * Matrix3(blocks.block(diagonal)) * s + (Matrix3::Identity() - s);
  }
  for (BlockSparseMatrix::ExtraBlock& extra : extraBlocks) {
    if (const Matrix3* s = filterOf(extra.row))
      extra.value = *s * extra.value;
    if (const Matrix3* s = filterOf(extra.column))
      extra.value = extra.value * *s;
  }
}

}  // namespace largesteps::cloth
