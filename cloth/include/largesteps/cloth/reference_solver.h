#pragma once
// A second, independent solve of the same constrained system with Eigen's sparse types, used by
// the tests and by `largesteps bench` to check and to compare against the filtered PCG.
// Constraints enter through the prefiltered SPD form (Ascher & Boxerman 2003):
//   (S A S + I - S) y = S (b - A z),  dv = y + z.

#include <Eigen/SparseCore>

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/constraints.h"

namespace largesteps::cloth {

using SparseMatrix = Eigen::SparseMatrix<double>;

SparseMatrix toEigenSparse(const BlockSparseMatrix& matrix);

// The block-diagonal filter S (3n x 3n), identity on free particles.
SparseMatrix filterMatrix(const ParticleFilter& filter, Index particleCount);

struct PrefilteredSystem {
  SparseMatrix matrix;   // S A S + I - S
  Vector rightHandSide;  // S (b - A z)
};

PrefilteredSystem prefilteredSystem(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                                    const ParticleFilter& filter,
                                    const Vector& targetVelocityChange);

struct ReferenceSolveResult {
  Vector velocityChange;
  int iterations = 0;             // 0 for the direct solve
  double relativeResidual = 0.0;  // |S (b - A dv)| / |S (b - A z)|, 2-norms
  bool succeeded = false;
};

// Sparse Cholesky (SimplicialLDLT): the exact solution to round-off.
ReferenceSolveResult solveDirect(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                                 const ParticleFilter& filter, const Vector& targetVelocityChange);

// Eigen's ConjugateGradient with its diagonal preconditioner; `tolerance` is Eigen's: the
// 2-norm of the residual relative to the right-hand side. The second form takes a prefiltered
// system built beforehand, so that a benchmark times the solve alone.
ReferenceSolveResult solveEigenConjugateGradient(const BlockSparseMatrix& matrix,
                                                 const Vector& rightHandSide,
                                                 const ParticleFilter& filter,
                                                 const Vector& targetVelocityChange,
                                                 double tolerance, int maxIterations);

Vector solveEigenConjugateGradient(const PrefilteredSystem& system,
                                   const Vector& targetVelocityChange, double tolerance,
                                   int maxIterations, int& iterations, bool& succeeded);

// |S (b - A dv)| / |S (b - A z)| for any dv: one accuracy measure for every solver.
double filteredRelativeResidual(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                                const ParticleFilter& filter, const Vector& targetVelocityChange,
                                const Vector& velocityChange);

}  // namespace largesteps::cloth
