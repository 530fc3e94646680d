#pragma once
// The prefiltered system of Ascher & Boxerman (2003): with the filter S of the constraints
// (constraints.h), A becomes S A S + I - S, symmetric positive definite and equal to the
// identity along the constrained directions. Only the rows and columns of constrained particles
// change: block (i, j) becomes S_i A_ij S_j, and each constrained diagonal block gains I - S_i.

#include <vector>

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/constraints.h"

namespace largesteps::cloth {

// In place. `positionOf` maps the filter's particle numbers to the matrix's rows when the
// matrix is stored in another order (multigrid_preconditioner.h); null when they agree.
void prefilterInPlace(BlockSparseMatrix& matrix, const ParticleFilter& filter,
                      const std::vector<Index>* positionOf = nullptr);

}  // namespace largesteps::cloth
