#pragma once
// Orders of the rows of a block pattern, for the multigrid levels (multigrid_preconditioner.h):
// a colouring, so that rows of one colour share no block and can be relaxed together, and a
// renumbering of the pattern in that order, so that each colour is a contiguous run of rows.

#include <vector>

#include "largesteps/cloth/aggregation.h"
#include "largesteps/cloth/block_sparse_matrix.h"

namespace largesteps::cloth {

// Greedy colouring in row order: no two rows coupled by the pattern share a colour. Returns the
// rows sorted by colour (stable) and, in colourStart, the first position of each colour.
std::vector<Index> colourOrder(const BlockSparsityPattern& pattern, std::vector<Index>& colourStart);

// The pattern renumbered so that row k is old row order[k]; positionOf[old row] = k and
// sourceSlot[new slot] = old slot.
BlockSparsityPattern renumber(const BlockSparsityPattern& pattern, const std::vector<Index>& order,
                              std::vector<Index>& positionOf, std::vector<Index>& sourceSlot);

// Renames the aggregates by positionOf and rebuilds the member lists.
void renameAggregates(Aggregation& aggregation, const std::vector<Index>& positionOf);

}  // namespace largesteps::cloth
