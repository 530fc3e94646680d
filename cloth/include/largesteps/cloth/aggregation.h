#pragma once
// Groups the particles of a cloth (or the aggregates of a coarser level) into aggregates of
// about four, from the matrix pattern alone: it works on any triangle mesh, not only on grids,
// and is built once per asset. Two rounds of greedy matching: first pair each node with a
// neighbour, then pair the pairs, each time choosing the neighbour joined by the most pattern
// entries (the strongest coupling by topology). On a grid this gives 2x2 blocks of particles.

#include <vector>

#include "largesteps/cloth/block_sparse_matrix.h"

namespace largesteps::cloth {

struct Aggregation {
  Index coarseCount = 0;
  std::vector<Index> aggregateOf;  // (fine rows) -> aggregate
  std::vector<Index> memberStart;  // (coarseCount + 1) into members
  std::vector<Index> members;      // fine rows of each aggregate, ascending
};

// `rounds` matchings (2 gives aggregates of up to 4 nodes).
Aggregation aggregateByMatching(const BlockSparsityPattern& pattern, int rounds = 2);

// The pattern of P^T A P for the piecewise-constant P of the aggregation.
BlockSparsityPattern coarsePattern(const BlockSparsityPattern& fine,
                                   const Aggregation& aggregation);

}  // namespace largesteps::cloth
