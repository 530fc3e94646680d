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
                             const PcgSettings& settings, Vector& velocityChange) {
  const Index n = matrix.rows();
  inverseDiagonal_.resize(n);
  for (Index i = 0; i < n; ++i) {
    inverseDiagonal_[i] = Matrix3(matrix.diagonalBlock(i)).inverse();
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
  matrix.multiply(targetVelocityChange, product_);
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

  matrix.multiply(velocityChange, product_);
  residual_ = rightHandSide - product_;
  filter.apply(residual_);
  applyPreconditioner(residual_, direction_);
  filter.apply(direction_);
  double current = residual_.dot(direction_);

  PcgResult result;
  const double threshold = settings.tolerance * settings.tolerance * reference;
  auto finish = [&](bool converged) {
    result.converged = converged;
    result.relativeResidual = std::sqrt(std::max(current, 0.0) / reference);
    return result;
  };
  if (current <= threshold) return finish(std::isfinite(current));
  while (result.iterations < settings.maxIterations) {
    matrix.multiply(direction_, product_);
    filter.apply(product_);
    const double curvature = direction_.dot(product_);
    if (!(curvature > 0.0)) {
      return finish(false);  // A is not positive definite on the free subspace, or NaN
    }
    const double step = current / curvature;
    velocityChange += step * direction_;
    residual_ -= step * product_;
    applyPreconditioner(residual_, preconditioned_);
    const double previous = current;
    current = residual_.dot(preconditioned_);
    ++result.iterations;
    if (!std::isfinite(current)) return finish(false);
    if (current <= threshold) return finish(true);
    direction_ = preconditioned_ + (current / previous) * direction_;
    filter.apply(direction_);
  }
  return finish(false);
}

}  // namespace largesteps::cloth
