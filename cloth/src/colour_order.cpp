#include "largesteps/cloth/colour_order.h"

#include <algorithm>
#include <utility>

namespace largesteps::cloth {

std::vector<Index> colourOrder(const BlockSparsityPattern& pattern,
                               std::vector<Index>& colourStart) {
  std::vector<Index> colour(pattern.rows, -1);
  std::vector<Index> seenBy;  // seenBy[c] == i when a neighbour of row i has colour c
  Index colourCount = 0;
  for (Index i = 0; i < pattern.rows; ++i) {
    for (Index slot = pattern.rowStart[i]; slot < pattern.rowStart[i + 1]; ++slot) {
      const Index c = colour[pattern.columns[slot]];
      if (c >= 0)
        seenBy[c] = i;
    }
    Index chosen = 0;
    while (chosen < colourCount && seenBy[chosen] == i)
      ++chosen;
    if (chosen == colourCount) {
      ++colourCount;
      seenBy.push_back(-1);
    }
    colour[i] = chosen;
  }
  colourStart.assign(colourCount + 1, 0);
  for (Index c : colour)
    ++colourStart[c + 1];
  for (Index c = 0; c < colourCount; ++c)
    colourStart[c + 1] += colourStart[c];
  std::vector<Index> order(pattern.rows);
  std::vector<Index> next(colourStart.begin(), colourStart.end() - 1);
  for (Index i = 0; i < pattern.rows; ++i)
    order[next[colour[i]]++] = i;
  return order;
}

BlockSparsityPattern renumber(const BlockSparsityPattern& pattern, const std::vector<Index>& order,
                              std::vector<Index>& positionOf, std::vector<Index>& sourceSlot) {
  positionOf.assign(pattern.rows, 0);
  for (Index k = 0; k < pattern.rows; ++k)
    positionOf[order[k]] = k;
  BlockSparsityPattern result;
  result.rows = pattern.rows;
  result.rowStart.assign(pattern.rows + 1, 0);
  result.diagonalSlot.assign(pattern.rows, -1);
  result.columns.reserve(pattern.columns.size());
  sourceSlot.clear();
  sourceSlot.reserve(pattern.columns.size());
  std::vector<std::pair<Index, Index>> row;  // (new column, old slot)
  for (Index k = 0; k < pattern.rows; ++k) {
    const Index old = order[k];
    row.clear();
    for (Index slot = pattern.rowStart[old]; slot < pattern.rowStart[old + 1]; ++slot) {
      row.emplace_back(positionOf[pattern.columns[slot]], slot);
    }
    std::sort(row.begin(), row.end());
    for (const auto& [column, slot] : row) {
      if (column == k)
        result.diagonalSlot[k] = static_cast<Index>(result.columns.size());
      result.columns.push_back(column);
      sourceSlot.push_back(slot);
    }
    result.rowStart[k + 1] = static_cast<Index>(result.columns.size());
  }
  return result;
}

void renameAggregates(Aggregation& aggregation, const std::vector<Index>& positionOf) {
  for (Index& aggregate : aggregation.aggregateOf)
    aggregate = positionOf[aggregate];
  aggregation.memberStart.assign(aggregation.coarseCount + 1, 0);
  for (Index aggregate : aggregation.aggregateOf)
    ++aggregation.memberStart[aggregate + 1];
  for (Index a = 0; a < aggregation.coarseCount; ++a) {
    aggregation.memberStart[a + 1] += aggregation.memberStart[a];
  }
  std::vector<Index> next(aggregation.memberStart.begin(), aggregation.memberStart.end() - 1);
  for (Index i = 0; i < static_cast<Index>(aggregation.aggregateOf.size()); ++i) {
    aggregation.members[next[aggregation.aggregateOf[i]]++] = i;
  }
}

}  // namespace largesteps::cloth
