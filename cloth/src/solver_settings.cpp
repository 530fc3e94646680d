#include "largesteps/cloth/solver_settings.h"

#include <algorithm>
#include <cmath>

namespace largesteps::cloth {

StoppingTest::StoppingTest(const PcgSettings& settings, double reference)
    : rule_(settings.stoppingRule),
      toleranceSquared_(settings.tolerance * settings.tolerance),
      budgetIterations_(settings.budgetIterations),
      delay_(std::clamp(settings.errorDelay, 1, 16)),
      reference_(reference) {}

bool StoppingTest::afterStep(double alpha, double rho, double velocityChangeMassNormSquared) {
  window_[steps_ % delay_] = alpha * rho;  // |y_k+1 - y_k|_A^2
  ++steps_;
  if (steps_ < delay_)
    return false;
  double moved = 0.0;
  for (int k = 0; k < delay_; ++k)
    moved += window_[k];
  const double size = velocityChangeMassNormSquared;
  estimatedError_ = size > 0.0 ? std::sqrt(moved / size) : 1.0;
  if (rule_ != StoppingRule::EnergyError)
    return false;
  return moved <= toleranceSquared_ * size || pastAllowance();
}

bool StoppingTest::residualMet(double rho) const {
  if (rule_ != StoppingRule::Residual)
    return false;
  return rho <= toleranceSquared_ * reference_ || pastAllowance();
}

double StoppingTest::relativeResidual(double rho) const {
  return reference_ > 0.0 ? std::sqrt(std::max(rho, 0.0) / reference_) : 0.0;
}

}  // namespace largesteps::cloth
