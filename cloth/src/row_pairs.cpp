#include "largesteps/cloth/row_pairs.h"

#include <algorithm>

#include "largesteps/cloth/parallel.h"

namespace largesteps::cloth {

void RowPairBlocks::build(const BlockSparsityPattern& pattern,
                          const std::vector<Index>& colourStart) {
  pairs.clear();
  offsets.clear();
  sourceSlots.clear();
  colourPairStart.assign(1, 0);
  // Appends one part of both rows: the slots [first[l], first[l] + count[l]) of row l, the
  // shorter padded.
  auto appendPart = [&](const Pair& pair, const Index first[2], const Index count[2]) {
    const Index longest = std::max(count[0], pair.rows == 2 ? count[1] : 0);
    for (Index k = 0; k < longest; ++k) {
      Index slot[2] = {-1, -1};
      for (Index lane = 0; lane < pair.rows; ++lane) {
        if (k < count[lane])
          slot[lane] = first[lane] + k;
      }
      const Index real = slot[0] >= 0 ? slot[0] : slot[1];
      for (Index lane = 0; lane < 2; ++lane) {
        offsets.push_back(3 * pattern.columns[slot[lane] >= 0 ? slot[lane] : real]);
        sourceSlots.push_back(slot[lane]);
      }
    }
  };
  for (std::size_t colour = 0; colour + 1 < colourStart.size(); ++colour) {
    for (Index row = colourStart[colour]; row < colourStart[colour + 1]; row += 2) {
      Pair pair;
      pair.row = row;
      pair.rows = std::min<Index>(2, colourStart[colour + 1] - row);
      Index lowerFirst[2] = {0, 0}, lowerCount[2] = {0, 0};
      Index diagonal[2] = {0, 0}, one[2] = {1, 1};
      Index upperFirst[2] = {0, 0}, upperCount[2] = {0, 0};
      for (Index lane = 0; lane < pair.rows; ++lane) {
        const Index i = row + lane;
        lowerFirst[lane] = pattern.rowStart[i];
        lowerCount[lane] = pattern.diagonalSlot[i] - pattern.rowStart[i];
        diagonal[lane] = pattern.diagonalSlot[i];
        upperFirst[lane] = pattern.diagonalSlot[i] + 1;
        upperCount[lane] = pattern.rowStart[i + 1] - pattern.diagonalSlot[i] - 1;
      }
      pair.begin = pairedSlotCount();
      appendPart(pair, lowerFirst, lowerCount);
      pair.diagonal = pairedSlotCount();
      appendPart(pair, diagonal, one);
      appendPart(pair, upperFirst, upperCount);
      pair.end = pairedSlotCount();
      pairs.push_back(pair);
    }
    colourPairStart.push_back(static_cast<Index>(pairs.size()));
  }
  values.assign(18 * static_cast<std::size_t>(pairedSlotCount()), 0.0);
  positionOfSlot.assign(pattern.slotCount(), -1);
  for (Index position = 0; position < 2 * pairedSlotCount(); ++position) {
    if (sourceSlots[position] >= 0)
      positionOfSlot[sourceSlots[position]] = position;
  }
}

void RowPairBlocks::fill(const double* source, const Index* renumbered, int threads) {
  static constexpr double kZeroBlock[9] = {};
  double* target = values.data();
  const Index* slots = sourceSlots.data();
  auto blockOf = [&](Index slot) -> const double* {
    if (slot < 0)
      return kZeroBlock;
    return source + 9 * (renumbered != nullptr ? renumbered[slot] : slot);
  };
  parallelFor(threads, pairedSlotCount(), [&](Index begin, Index end) {
    for (Index k = begin; k < end; ++k) {
      // Padding copies zeros: no branch per entry, and both rows interleave in one pass.
      const double* first = blockOf(slots[2 * k]);
      const double* second = blockOf(slots[2 * k + 1]);
      double* out = target + 18 * k;
      for (int entry = 0; entry < 9; ++entry) {
        out[2 * entry] = first[entry];
        out[2 * entry + 1] = second[entry];
      }
    }
  });
}

}  // namespace largesteps::cloth
