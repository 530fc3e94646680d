#include "largesteps/engine/run_statistics.h"

#include <algorithm>
#include <cmath>

namespace largesteps::engine {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * double(values.size())));
  return values[std::min(values.size() - 1, rank > 0 ? rank - 1 : 0)];
}

void RunRecorder::record(const cloth::FrameProfile& frame, bool overBudget) {
  frames_.push_back(frame);
  if (overBudget) ++framesOverBudget_;
}

RunStatistics RunRecorder::statistics() const {
  RunStatistics s;
  s.frames = static_cast<int>(frames_.size());
  s.framesOverBudget = framesOverBudget_;
  std::vector<double> total, wall, forces, assembly, solve, integrate, collide;
  for (const cloth::FrameProfile& f : frames_) {
    s.steps += f.steps;
    s.rejected += f.rejected;
    s.stepsAtFloor += f.stepsAtFloor;
    s.failedFrames += f.failed ? 1 : 0;
    s.cgIterations += f.cgIterations;
    s.msForcesTotal += f.msForces;
    s.msAssemblyTotal += f.msAssembly;
    s.msSolveTotal += f.msSolve;
    s.msIntegrateTotal += f.msIntegrate;
    s.msCollideTotal += f.msCollide;
    s.maxContacts = std::max(s.maxContacts, f.contacts);
    s.maxSelfContacts = std::max(s.maxSelfContacts, f.selfContacts);
    s.crossingRejections += f.crossingRejections;
    s.maxPenetrations = std::max(s.maxPenetrations, f.penetrations);
    collide.push_back(f.msCollide);
    s.msTotal += f.cpuMsTotal;
    s.msWallTotal += f.msTotal;
    s.peakStrain = std::max(s.peakStrain, f.maxStrain);
    s.strainLimitedSteps += f.strainLimitedSteps;
    s.peakStrainBeforeLimit = std::max(s.peakStrainBeforeLimit, f.strainBeforeLimitMax);
    s.budgetMs = std::max(s.budgetMs, f.budgetMs);
    s.budgetMsUsedMax = std::max(s.budgetMsUsedMax, f.budgetMsUsed);
    s.solveErrorMax = std::max(s.solveErrorMax, f.solveErrorMax);
    s.subdivisionsRefused += f.subdivisionsRefused;
    total.push_back(f.cpuMsTotal);
    wall.push_back(f.msTotal);
    forces.push_back(f.msForces);
    assembly.push_back(f.msAssembly);
    solve.push_back(f.msSolve);
    integrate.push_back(f.msIntegrate);
  }
  if (!frames_.empty()) s.finalStrain = frames_.back().maxStrain;
  s.msMedian = quantile(total, 0.5);
  s.msP95 = quantile(total, 0.95);
  s.msMax = quantile(total, 1.0);
  s.msWallMedian = quantile(wall, 0.5);
  s.msMean = s.frames > 0 ? s.msTotal / s.frames : 0.0;
  s.msForcesMedian = quantile(forces, 0.5);
  s.msAssemblyMedian = quantile(assembly, 0.5);
  s.msSolveMedian = quantile(solve, 0.5);
  s.msIntegrateMedian = quantile(integrate, 0.5);
  s.msCollideMedian = quantile(collide, 0.5);
  return s;
}

}  // namespace largesteps::engine
