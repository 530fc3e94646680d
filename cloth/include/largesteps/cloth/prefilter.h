#pragma once
// The prefiltered system of Ascher & Boxerman (2003): with the filter S of the constraints
// (constraints.h), A becomes S A S + I - S, symmetric positive definite and equal to the
// identity along the constrained directions. Only the rows and columns of constrained particles
// change: block (i, j) becomes S_i A_ij S_j, and each constrained diagonal block gains I - S_i.

#include <vector>

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/row_pairs.h"

namespace largesteps::cloth {

// In place, on the blocks of `pattern` stored in `blocks` and on the extra blocks.
// `positionOf` maps the filter's particle numbers to the pattern's rows when the matrix is
// stored in another order (multigrid_preconditioner.h); null when they agree.
void prefilterInPlace(const BlockSparsityPattern& pattern, RowPairBlocks& blocks,
                      std::vector<BlockSparseMatrix::ExtraBlock>& extraBlocks,
                      const ParticleFilter& filter, const std::vector<Index>* positionOf = nullptr);

}  // namespace largesteps::cloth
