#include "largesteps/cloth/filtered_pcg.h"

#include <algorithm>
#include <cmath>

namespace largesteps::cloth {

void FilteredPcg::applyPreconditioner(const Vector& in, Vector& out) const {
  const Index n = static_cast<Index>(inverseDiagonal_.size());
  for (Index i = 0; i < n; ++i) {
    particle(out, i) = inverseDiagonal_[i] * particle(in, i);
  }
}

PcgResult FilteredPcg::solve(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                             const ParticleFilter& filter, const Vector& targetVelocityChange,
                             const PcgSettings& settings, Vector& velocityChange,
                             const std::vector<double>* masses) {
  symmetric_.assign(matrix);
  const Index n = symmetric_.rows();
  inverseDiagonal_.resize(n);
  for (Index i = 0; i < n; ++i) {
    inverseDiagonal_[i] = Matrix3(symmetric_.diagonalBlock(i)).inverse();
  }
  residual_.resize(3 * n);
  direction_.resize(3 * n);
  product_.resize(3 * n);
  preconditioned_.resize(3 * n);

  // Start: dv = S dv_warm + (I - S) z, so the constraints hold from the first iterate.
  if (settings.warmStart) {
    filter.apply(velocityChange);
    velocityChange += targetVelocityChange;
  } else {
    velocityChange = targetVelocityChange;
  }

  // d0 = S (b - A z) measured in P^-1: the residual of the cold start dv = z (Ascher & Boxerman
  // 2003). The paper's filter(b) alone misses a system driven only by moving constraints
  // (b = 0, z != 0), where it would stop at once with the wrong answer.
  symmetric_.multiply(targetVelocityChange, product_);
  residual_ = rightHandSide - product_;
  filter.apply(residual_);
  applyPreconditioner(residual_, preconditioned_);
  const double reference = residual_.dot(preconditioned_);
  if (!(reference > 0.0)) {
    // Nothing drives the free directions: the exact answer is dv = z.
    velocityChange = targetVelocityChange;
    PcgResult result;
    result.converged = std::isfinite(reference);
    return result;
  }

  if (settings.warmStart) {
    symmetric_.multiply(velocityChange, product_);
    residual_ = rightHandSide - product_;
    filter.apply(residual_);
    applyPreconditioner(residual_, preconditioned_);
  }
  direction_ = preconditioned_;
  filter.apply(direction_);
  double current = residual_.dot(direction_);

  PcgResult result;
  StoppingTest stopping(settings, reference);
  auto finish = [&](bool converged) {
    result.converged = converged;
    result.relativeResidual = stopping.relativeResidual(current);
    result.estimatedError = stopping.estimatedError();
    return result;
  };
  if (stopping.residualMet(current) || current == 0.0)
    return finish(std::isfinite(current));

  double* solution = velocityChange.data();
  double* residual = residual_.data();
  double* direction = direction_.data();
  double* product = product_.data();
  double* preconditioned = preconditioned_.data();
  while (result.iterations < settings.maxIterations) {
    // q = A c; c is filtered, so c^T S q = c^T q and the curvature comes with the product.
    const double curvature = symmetric_.multiply(direction_, product_);
    filter.apply(product_);
    if (!(curvature > 0.0)) {
      return finish(false);  // A is not positive definite on the free subspace, or NaN
    }
    const double step = current / curvature;
    // One pass: dv += alpha c, r -= alpha q, s = P^-1 r, r^T s and |dv|_m^2.
    const double previous = current;
    current = 0.0;
    double massNormSquared = 0.0;
    for (Index i = 0; i < n; ++i) {
      const Index k = 3 * i;
      double speedSquared = 0.0;
      for (int axis = 0; axis < 3; ++axis) {
        solution[k + axis] += step * direction[k + axis];
        residual[k + axis] -= step * product[k + axis];
        speedSquared += solution[k + axis] * solution[k + axis];
      }
      massNormSquared += (masses != nullptr ? (*masses)[i] : 1.0) * speedSquared;
      const Matrix3& inverse = inverseDiagonal_[i];
      for (int row = 0; row < 3; ++row) {
        const double value = inverse(row, 0) * residual[k] + inverse(row, 1) * residual[k + 1] +
                             inverse(row, 2) * residual[k + 2];
        preconditioned[k + row] = value;
        current += residual[k + row] * value;
      }
    }
    ++result.iterations;
    const bool errorMet = stopping.afterStep(step, previous, massNormSquared);
    if (!std::isfinite(current))
      return finish(false);
    if (errorMet || stopping.residualMet(current))
      return finish(true);
    const double beta = current / previous;
    for (Index k = 0; k < 3 * n; ++k)
      direction[k] = preconditioned[k] + beta * direction[k];
    filter.apply(direction_);
  }
  return finish(false);
}

}  // namespace largesteps::cloth
