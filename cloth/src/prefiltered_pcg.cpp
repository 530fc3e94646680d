#include "largesteps/cloth/prefiltered_pcg.h"

#include <cmath>

#include "largesteps/cloth/parallel.h"

namespace largesteps::cloth {

void PrefilteredPcg::precondition(const ParticleFilter& filter, Vector& out) {
  multigrid_.apply(residual_, out);
  filter.apply(out);
}

PcgResult PrefilteredPcg::solve(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                                const ParticleFilter& filter, const Vector& targetVelocityChange,
                                const PcgSettings& settings, int threads, Vector& velocityChange,
                                const std::vector<double>* masses) {
  threads_ = std::max(1, threads);
  const Index n = matrix.rows();
  if (multigrid_.builtFor() != &matrix.pattern() || multigrid_.levelsDiffer(settings.multigrid)) {
    multigrid_.build(matrix.sharedPattern(), settings.multigrid);
    rightHandSide_.setZero(3 * n);
    residual_.setZero(3 * n);
    direction_.setZero(3 * n);
    product_.setZero(3 * n);
    preconditioned_.setZero(3 * n);
    solution_.setZero(3 * n);
  }
  multigrid_.setCycle(settings.multigrid);

  PcgResult result;
  // c = S (b - A z), from the unfiltered matrix.
  matrix.multiplyAndDot(targetVelocityChange, product_, threads_, partials_);
  rightHandSide_ = rightHandSide - product_;
  filter.apply(rightHandSide_);
  if (!multigrid_.update(matrix, filter, threads_)) {
    velocityChange = targetVelocityChange;
    return result;  // a singular diagonal block or coarse level: not converged
  }

  // The reference of the Residual rule: the cold start's preconditioned residual.
  residual_ = rightHandSide_;
  precondition(filter, preconditioned_);
  const double reference = residual_.dot(preconditioned_);
  if (!(reference > 0.0)) {
    // Nothing drives the free directions: the exact answer is dv = z.
    velocityChange = targetVelocityChange;
    result.converged = std::isfinite(reference);
    return result;
  }
  // A warm start needs the previous dv of this cloth; anything else starts cold.
  if (settings.warmStart && velocityChange.size() == 3 * n) {
    solution_ = velocityChange;
    filter.apply(solution_);
    matrix.multiplyAndDot(solution_, product_, threads_, partials_);
    residual_ = rightHandSide_ - product_;
    filter.apply(residual_);
    precondition(filter, preconditioned_);
  } else {
    solution_.setZero();
  }
  direction_ = preconditioned_;
  double rho = residual_.dot(preconditioned_);

  StoppingTest stopping(settings, reference);
  auto finish = [&](bool converged) {
    result.converged = converged;
    result.relativeResidual = stopping.relativeResidual(rho);
    result.estimatedError = stopping.estimatedError();
    velocityChange = solution_ + targetVelocityChange;
    return result;
  };
  if (stopping.residualMet(rho) || rho == 0.0)
    return finish(std::isfinite(rho));

  double* y = solution_.data();
  double* r = residual_.data();
  double* p = direction_.data();
  double* q = product_.data();
  const double* z = targetVelocityChange.data();
  const Index size = 3 * n;
  while (result.iterations < settings.maxIterations) {
    // q = M p and p^T M p in one pass: p is in the range of S, so M p = S A p and
    // p^T M p = p^T A p; the unfiltered A serves.
    const double curvature = matrix.multiplyAndDot(direction_, product_, threads_, partials_);
    filter.apply(product_);
    if (!(curvature > 0.0))
      return finish(false);  // not positive definite, or NaN
    const double alpha = rho / curvature;
    // y += alpha p, r -= alpha q, and |y + z|_m^2, in one pass over particles.
    const double massNormSquared = parallelSum(
        threads_, n, partials_,
        [&](Index b, Index e) {
          double sum = 0.0;
          for (Index i = b; i < e; ++i) {
            double speedSquared = 0.0;
            for (Index k = 3 * i; k < 3 * i + 3; ++k) {
              y[k] += alpha * p[k];
              r[k] -= alpha * q[k];
              speedSquared += (y[k] + z[k]) * (y[k] + z[k]);
            }
            sum += (masses != nullptr ? (*masses)[i] : 1.0) * speedSquared;
          }
          return sum;
        },
        kVectorParallelThreshold / 3);
    const bool errorMet = stopping.afterStep(alpha, rho, massNormSquared);
    ++result.iterations;
    if (errorMet)
      return finish(true);
    precondition(filter, preconditioned_);
    const double previous = rho;
    const double* s = preconditioned_.data();
    rho = parallelSum(
        threads_, size, partials_,
        [&](Index b, Index e) {
          double dot = 0.0;
          for (Index k = b; k < e; ++k)
            dot += r[k] * s[k];
          return dot;
        },
        kVectorParallelThreshold);
    if (!std::isfinite(rho))
      return finish(false);
    // rho = 0: the residual vanished, the iterate is exact.
    if (stopping.residualMet(rho) || rho == 0.0)
      return finish(true);
    const double beta = rho / previous;
    parallelFor(
        threads_, size,
        [&](Index b, Index e) {
          for (Index k = b; k < e; ++k)
            p[k] = s[k] + beta * p[k];
        },
        kVectorParallelThreshold);
  }
  return finish(false);
}

double PrefilteredPcg::bytesPerIteration() const {
  const BlockSparsityPattern* built = multigrid_.builtFor();
  if (built == nullptr)
    return 0.0;
  const BlockSparsityPattern& pattern = *built;
  return 76.0 * pattern.slotCount() + 4.0 * pattern.rows + multigrid_.bytesPerApplication();
}

}  // namespace largesteps::cloth
