#include "largesteps/cloth/prefiltered_pcg.h"

#include <cmath>

#include "largesteps/cloth/parallel.h"

namespace largesteps::cloth {

void PrefilteredPcg::precondition() {
  multigrid_.applyInOrder(residual_, preconditioned_, &cycleResidual_);
  storedFilter_.apply(preconditioned_);
}

double PrefilteredPcg::productOfPreconditioned() {
  // s = S x for the cycle's output x, and M x = r - (r - M x); with M (I - S) = I - S (S is a
  // projection) and M s in the range of S, M s = S (r - (r - M x)).
  const double* r = residual_.data();
  const double* s = preconditioned_.data();
  const double* cycle = cycleResidual_.data();
  double* product = productOfPreconditioned_.data();
  const double rho = parallelSum(
      threads_, static_cast<Index>(residual_.size()), partials_,
      [&](Index begin, Index end) {
        double dot = 0.0;
        for (Index k = begin; k < end; ++k) {
          dot += r[k] * s[k];
          product[k] = r[k] - cycle[k];
        }
        return dot;
      },
      kVectorParallelThreshold);
  storedFilter_.apply(productOfPreconditioned_);
  return rho;
}

void PrefilteredPcg::prepare(const BlockSparseMatrix& matrix, const MultigridSettings& settings) {
  if (multigrid_.builtFor() == &matrix.pattern() && !multigrid_.levelsDiffer(settings))
    return;
  multigrid_.build(matrix.sharedPattern(), settings);
  const Index n = matrix.rows();
  for (Vector* vector : {&rightHandSide_, &target_, &residual_, &direction_, &product_,
                         &preconditioned_, &solution_, &cycleResidual_, &productOfPreconditioned_})
    vector->setZero(3 * n);
  masses_.assign(n, 1.0);
}

PcgResult PrefilteredPcg::solve(const BlockSparseMatrix& matrix, const Vector& rightHandSide,
                                const ParticleFilter& filter, const Vector& targetVelocityChange,
                                const PcgSettings& settings, int threads, Vector& velocityChange,
                                const std::vector<double>* masses) {
  threads_ = std::max(1, threads);
  const Index n = matrix.rows();
  prepare(matrix, settings.multigrid);
  multigrid_.setCycle(settings.multigrid);

  PcgResult result;
  // c = S (b - A z), from the unfiltered matrix, in the caller's order (product_ is scratch).
  // z is zero but for constrained particles, usually a few: then A z takes their columns alone.
  support_.clear();
  for (Index i = 0; i < n; ++i) {
    if (particle(targetVelocityChange, i) != Vector3::Zero())
      support_.push_back(i);
  }
  if (4 * static_cast<Index>(support_.size()) < n) {
    matrix.multiplySupported(targetVelocityChange, support_, inSupport_, product_);
  } else {
    matrix.multiplyAndDot(targetVelocityChange, product_, threads_, partials_);
  }
  residual_ = rightHandSide - product_;
  filter.apply(residual_);
  if (!multigrid_.update(matrix, filter, threads_)) {
    velocityChange = targetVelocityChange;
    return result;  // a singular diagonal block or coarse level: not converged
  }
  // The iteration runs in the multigrid's storage order, on its finest matrix S A S + I - S:
  // the cycle's input and output need no renumbering. c, z, the masses and S are renumbered
  // once here.
  const std::vector<Index>& order = multigrid_.order();
  for (Index k = 0; k < n; ++k) {
    particle(rightHandSide_, k) = particle(residual_, order[k]);
    particle(target_, k) = particle(targetVelocityChange, order[k]);
    masses_[k] = masses != nullptr ? (*masses)[order[k]] : 1.0;
  }
  storedFilter_.particles.clear();
  storedFilter_.filters.clear();
  for (std::size_t k = 0; k < filter.particles.size(); ++k) {
    storedFilter_.particles.push_back(multigrid_.positionOf()[filter.particles[k]]);
    storedFilter_.filters.push_back(filter.filters[k]);
  }

  // The reference of the Residual rule: the cold start's preconditioned residual.
  residual_ = rightHandSide_;
  precondition();
  double rho = productOfPreconditioned();
  const double reference = rho;
  if (!(reference > 0.0)) {
    // Nothing drives the free directions: the exact answer is dv = z.
    velocityChange = targetVelocityChange;
    result.converged = std::isfinite(reference);
    return result;
  }
  // A warm start needs the previous dv of this cloth; anything else starts cold.
  if (settings.warmStart && velocityChange.size() == 3 * n) {
    for (Index k = 0; k < n; ++k)
      particle(solution_, k) = particle(velocityChange, order[k]);
    storedFilter_.apply(solution_);
    multigrid_.multiplyFinest(solution_, product_);
    residual_ = rightHandSide_ - product_;
    storedFilter_.apply(residual_);
    precondition();
    rho = productOfPreconditioned();
  } else {
    solution_.setZero();
  }
  direction_ = preconditioned_;
  product_ = productOfPreconditioned_;

  StoppingTest stopping(settings, reference);
  auto finish = [&](bool converged) {
    result.converged = converged;
    result.relativeResidual = stopping.relativeResidual(rho);
    result.estimatedError = stopping.estimatedError();
    for (Index k = 0; k < n; ++k) {
      particle(velocityChange, order[k]) = particle(solution_, k) + particle(target_, k);
    }
    return result;
  };
  if (velocityChange.size() != 3 * n)
    velocityChange.resize(3 * n);
  if (stopping.residualMet(rho) || rho == 0.0)
    return finish(std::isfinite(rho));

  double* y = solution_.data();
  double* r = residual_.data();
  double* p = direction_.data();
  double* q = product_.data();
  const double* z = target_.data();
  const double* mass = masses_.data();
  const Index size = 3 * n;
  // q = M p for the first direction p = s; later ones follow p = s + beta p as
  // q = M s + beta q, so no iteration multiplies by M (M s comes with the cycle).
  double curvature = parallelSum(
      threads_, size, partials_,
      [&](Index b, Index e) {
        double dot = 0.0;
        for (Index k = b; k < e; ++k)
          dot += p[k] * q[k];
        return dot;
      },
      kVectorParallelThreshold);
  while (result.iterations < settings.maxIterations) {
    if (!(curvature > 0.0))
      return finish(false);  // not positive definite, or NaN
    const double alpha = rho / curvature;
    // y += alpha p, r -= alpha q, and |y + z|_m^2, in one pass over particles.
    const double massNormSquared = parallelSum(
        threads_, n, partials_,
        [&](Index b, Index e) {
          double sum = 0.0;
          // Written out per component: as a loop of three the compiler kept its counter.
          for (Index i = b; i < e; ++i) {
            const Index k = 3 * i;
            y[k] += alpha * p[k];
            y[k + 1] += alpha * p[k + 1];
            y[k + 2] += alpha * p[k + 2];
            r[k] -= alpha * q[k];
            r[k + 1] -= alpha * q[k + 1];
            r[k + 2] -= alpha * q[k + 2];
            const double v0 = y[k] + z[k], v1 = y[k + 1] + z[k + 1], v2 = y[k + 2] + z[k + 2];
            sum += mass[i] * (v0 * v0 + v1 * v1 + v2 * v2);
          }
          return sum;
        },
        kVectorParallelThreshold / 3);
    const bool errorMet = stopping.afterStep(alpha, rho, massNormSquared);
    ++result.iterations;
    if (errorMet)
      return finish(true);
    precondition();
    const double previous = rho;
    rho = productOfPreconditioned();
    if (!std::isfinite(rho))
      return finish(false);
    // rho = 0: the residual vanished, the iterate is exact.
    if (stopping.residualMet(rho) || rho == 0.0)
      return finish(true);
    const double beta = rho / previous;
    const double* s = preconditioned_.data();
    const double* ms = productOfPreconditioned_.data();
    curvature = parallelSum(
        threads_, size, partials_,
        [&](Index b, Index e) {
          double dot = 0.0;
          for (Index k = b; k < e; ++k) {
            p[k] = s[k] + beta * p[k];
            q[k] = ms[k] + beta * q[k];
            dot += p[k] * q[k];
          }
          return dot;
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
  // The half product reads the blocks left of the diagonal: about half of them.
  return 0.5 * (76.0 * pattern.slotCount() + 4.0 * pattern.rows) + multigrid_.bytesPerApplication();
}

}  // namespace largesteps::cloth
