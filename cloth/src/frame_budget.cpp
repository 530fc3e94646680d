#include "largesteps/cloth/frame_budget.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "largesteps/cloth/stage_timer.h"

namespace largesteps::cloth {

double ThreadCpuClock::milliseconds(const WorkDone&) {
  return threadCpuMilliseconds();
}

void StepCostModel::learn(int attemptIterations, double attemptMs) {
  const double k = attemptIterations;
  weight = kForgetting * weight + 1.0;
  iterations = kForgetting * iterations + k;
  iterationsSquared = kForgetting * iterationsSquared + k * k;
  cost = kForgetting * cost + attemptMs;
  iterationCost = kForgetting * iterationCost + k * attemptMs;
  costSquared = kForgetting * costSquared + attemptMs * attemptMs;
}

double StepCostModel::residualMs() const {
  if (!(weight > 0.0))
    return 0.0;
  // The weighted mean of (cost - a - b k)^2 from the sums: E[c^2] - 2 a E[c] - 2 b E[kc]
  // + a^2 + 2 a b E[k] + b^2 E[k^2].
  const double a = fixedMs(), b = iterationMs();
  const double meanCost = cost / weight, meanIterations = iterations / weight;
  const double square = costSquared / weight - 2.0 * a * meanCost -
                        2.0 * b * iterationCost / weight + a * a +
                        2.0 * a * b * meanIterations + b * b * iterationsSquared / weight;
  // The sums cancel to about 1e-16 of the squared cost; below a millionth it is rounding.
  if (!(square > 1e-12 * meanCost * meanCost))
    return 0.0;
  return std::sqrt(square);
}

double StepCostModel::iterationMs() const {
  if (!(weight > 0.0))
    return 0.0;
  const double meanIterations = iterations / weight;
  const double meanCost = cost / weight;
  if (!(meanIterations > 0.0))
    return 0.0;
  // The share of the mean cost per iteration if the fixed part were a third of it (the split
  // measured on the samples: forces, assembly and contact are a quarter to a third of a step).
  const double prior = (2.0 / 3.0) * meanCost / meanIterations;
  const double variance = iterationsSquared / weight - meanIterations * meanIterations;
  // Fewer than about one iteration of spread: no slope to read, keep the prior.
  if (!(variance >= 1.0))
    return prior;
  const double slope = (iterationCost / weight - meanIterations * meanCost) / variance;
  // Timing noise on a shared machine can tilt the fit; no reading puts less than a tenth, or
  // more than all but a twentieth, of the mean cost into the iterations.
  const double perIterationOfMean = meanCost / meanIterations;
  return std::clamp(slope, 0.1 * perIterationOfMean, 0.95 * perIterationOfMean);
}

double StepCostModel::fixedMs() const {
  if (!(weight > 0.0))
    return 0.0;
  return std::max(0.0, cost / weight - iterationMs() * iterations / weight);
}

double FrameBudget::now() {
  return clock_ != nullptr ? clock_->milliseconds(work_) : cpuClock_.milliseconds(work_);
}

void FrameBudget::beginFrame() {
  frameStartMs_ = now();
  attemptStartMs_ = frameStartMs_;
}

double FrameBudget::elapsedMs() {
  return now() - frameStartMs_;
}

void FrameBudget::solved(int iterations) {
  ++work_.attempts;
  work_.cgIterations += iterations;
  lastIterations_ = iterations;
}

void FrameBudget::attempted() {
  const double end = now();
  if (started_)
    model_.learn(lastIterations_, end - attemptStartMs_);
  started_ = true;
  attemptStartMs_ = end;
}

AttemptAllowance FrameBudget::allowance(const BudgetSettings& settings, double remaining,
                                        double stepSize, double maxStep) {
  AttemptAllowance allowance;
  allowance.stepSize = stepSize;
  if (!(settings.budgetMs > 0.0))
    return allowance;
  // Nothing learned yet (the cloth's first attempt, which pays for building the solver, is not
  // learned from): the least the budget allows, once.
  if (!model_.trained()) {
    allowance.iterations = settings.minimumIterations;
    return allowance;
  }
  const double left = leftMs(settings);
  const double typical = std::max(typicalCostMs(), 1e-9);
  // Steps the stepper's size needs to finish the frame, and steps the budget can pay for at
  // the usual cost; at least the steps of the largest size (one frame) allowed.
  const double wanted = stepsToCover(remaining, stepSize);
  const double fewest = stepsToCover(remaining, maxStep);
  const double affordable = std::max(fewest, std::floor(left / typical));
  double steps = wanted;
  if (wanted > affordable) {
    steps = std::max(1.0, affordable);
    allowance.stepSize = std::min(maxStep, remaining / steps);
    allowance.widened = allowance.stepSize > stepSize * (1.0 + 1e-12);
  }
  // This attempt's share of what is left, less its fixed part, in iterations.
  const double share = left / steps - model_.fixedMs();
  const double perIteration = std::max(model_.iterationMs(), 1e-12);
  const double iterations = std::floor(share / perIteration);
  allowance.iterations = static_cast<int>(std::clamp(
      iterations, double(settings.minimumIterations), double(std::numeric_limits<int>::max() / 2)));
  return allowance;
}

bool FrameBudget::affords(const BudgetSettings& settings, double remaining, double stepSize) {
  if (!(settings.budgetMs > 0.0) || !model_.trained())
    return true;
  return stepsToCover(remaining, stepSize) * typicalCostMs() <= leftMs(settings);
}

}  // namespace largesteps::cloth
