#include "largesteps/cloth/reference_solver.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>

namespace largesteps::cloth {

SparseMatrix toEigenSparse(const BlockSparseMatrix& matrix) {
  const BlockSparsityPattern& pattern = matrix.pattern();
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(9 * (pattern.columns.size() + matrix.extraBlocks().size()));
  auto addBlock = [&](Index row, Index column, const Matrix3& block) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        entries.emplace_back(3 * row + a, 3 * column + b, block(a, b));
  };
  for (Index i = 0; i < pattern.rows; ++i) {
    for (Index slot = pattern.rowStart[i]; slot < pattern.rowStart[i + 1]; ++slot) {
      addBlock(i, pattern.columns[slot], matrix.block(slot));
    }
  }
  for (const auto& extra : matrix.extraBlocks())
    addBlock(extra.row, extra.column, extra.value);
  SparseMatrix sparse(3 * pattern.rows, 3 * pattern.rows);
  sparse.setFromTriplets(entries.begin(), entries.end());
  return sparse;
}

SparseMatrix filterMatrix(const ParticleFilter& filter, Index particleCount) {
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<bool> constrained(particleCount, false);
  for (std::size_t k = 0; k < filter.particles.size(); ++k) {
    const Index p = filter.particles[k];
    constrained[p] = true;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        entries.emplace_back(3 * p + a, 3 * p + b, filter.filters[k](a, b));
  }
  for (Index p = 0; p < particleCount; ++p) {
    if (constrained[p])
      continue;
    for (int a = 0; a < 3; ++a)
      entries.emplace_back(3 * p + a, 3 * p + a, 1.0);
  }
  SparseMatrix sparse(3 * particleCount, 3 * particleCount);
  sparse.setFromTriplets(entries.begin(), entries.end());
  return sparse;
}

PrefilteredSystem prefilteredSystem(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                                    const ParticleFilter& filter,
                                    const Vector& targetVelocityChange) {
  const SparseMatrix a = toEigenSparse(matrix);
  const SparseMatrix s = filterMatrix(filter, matrix.rows());
  SparseMatrix identity(a.rows(), a.cols());
  identity.setIdentity();
  PrefilteredSystem system;
  system.matrix = s * a * s + identity - s;
  system.rightHandSide = s * (rightHandSide - a * targetVelocityChange);
  return system;
}

double filteredRelativeResidual(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                                const ParticleFilter& filter, const Vector& targetVelocityChange,
                                const Vector& velocityChange) {
  Vector product(rightHandSide.size());
  matrix.multiply(targetVelocityChange, product);
  Vector reference = rightHandSide - product;
  filter.apply(reference);
  matrix.multiply(velocityChange, product);
  Vector residual = rightHandSide - product;
  filter.apply(residual);
  const double scale = reference.norm();
  return scale > 0.0 ? residual.norm() / scale : residual.norm();
}

ReferenceSolveResult solveDirect(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                                 const ParticleFilter& filter, const Vector& targetVelocityChange) {
  const PrefilteredSystem system =
      prefilteredSystem(matrix, rightHandSide, filter, targetVelocityChange);
  Eigen::SimplicialLDLT<SparseMatrix> factorisation(system.matrix);
  ReferenceSolveResult result;
  result.succeeded = factorisation.info() == Eigen::Success;
  if (!result.succeeded)
    return result;
  result.velocityChange = factorisation.solve(system.rightHandSide) + targetVelocityChange;
  result.relativeResidual = filteredRelativeResidual(matrix, rightHandSide, filter,
                                                     targetVelocityChange, result.velocityChange);
  return result;
}

ReferenceSolveResult solveEigenConjugateGradient(const BlockSparseMatrix& matrix,
                                                 const Vector& rightHandSide,
                                                 const ParticleFilter& filter,
                                                 const Vector& targetVelocityChange,
                                                 double tolerance, int maxIterations) {
  const PrefilteredSystem system =
      prefilteredSystem(matrix, rightHandSide, filter, targetVelocityChange);
  ReferenceSolveResult result;
  result.velocityChange = solveEigenConjugateGradient(
      system, targetVelocityChange, tolerance, maxIterations, result.iterations, result.succeeded);
  result.relativeResidual = filteredRelativeResidual(matrix, rightHandSide, filter,
                                                     targetVelocityChange, result.velocityChange);
  return result;
}

Vector solveEigenConjugateGradient(const PrefilteredSystem& system,
                                   const Vector& targetVelocityChange, double tolerance,
                                   int maxIterations, int& iterations, bool& succeeded) {
  Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper> solver;
  solver.setTolerance(tolerance);
  solver.setMaxIterations(maxIterations);
  solver.compute(system.matrix);
  Vector velocityChange = solver.solve(system.rightHandSide) + targetVelocityChange;
  iterations = static_cast<int>(solver.iterations());
  succeeded = solver.info() == Eigen::Success;
  return velocityChange;
}

}  // namespace largesteps::cloth
