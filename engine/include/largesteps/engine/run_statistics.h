#pragma once
// Figures over a whole run of one cloth, from its frame profiles: what the summary of
// `largesteps run` prints and what `largesteps bench` reports.

#include <vector>

#include "largesteps/cloth/step_profile.h"

namespace largesteps::engine {

struct RunStatistics {
  int frames = 0;
  int steps = 0, rejected = 0, stepsAtFloor = 0, failedFrames = 0, framesOverBudget = 0;
  long cgIterations = 0;
  // Per frame, CPU ms of the stepping thread (steadier than wall-clock on a shared machine).
  double msMedian = 0.0, msP95 = 0.0, msMax = 0.0, msMean = 0.0;
  double msWallMedian = 0.0, msWallTotal = 0.0;  // the same frames, wall-clock
  double msForcesMedian = 0.0, msAssemblyMedian = 0.0, msSolveMedian = 0.0,
         msIntegrateMedian = 0.0, msCollideMedian = 0.0;
  // Stage times are wall-clock; msTotal is CPU.
  double msForcesTotal = 0.0, msAssemblyTotal = 0.0, msSolveTotal = 0.0, msIntegrateTotal = 0.0,
         msCollideTotal = 0.0, msTotal = 0.0;
  // Contact: the most particles held by obstacles and cloth-cloth springs at a frame end, the
  // steps halved for a crossing, and the worst count of particles inside an obstacle.
  int maxContacts = 0, maxSelfContacts = 0, crossingRejections = 0, maxPenetrations = 0;
  double peakStrain = 0.0, finalStrain = 0.0;
  // Strain limiting: steps it corrected, and the largest strain it found before correcting.
  int strainLimitedSteps = 0;
  double peakStrainBeforeLimit = 0.0;
  // The budget (frame_budget.h): the largest budget of a frame (0: none), the largest cost by
  // the budget's clock, the loosest solve accepted and the subdivisions refused over the run.
  double budgetMs = 0.0, budgetMsUsedMax = 0.0, solveErrorMax = 0.0;
  int subdivisionsRefused = 0;

  double stepsPerFrame() const { return frames > 0 ? double(steps) / frames : 0.0; }
  // Over every attempted step, rejected ones included.
  double cgIterationsPerStep() const {
    return steps + rejected > 0 ? double(cgIterations) / (steps + rejected) : 0.0;
  }
};

class RunRecorder {
 public:
  void record(const cloth::FrameProfile& frame, bool overBudget);
  RunStatistics statistics() const;
  const std::vector<cloth::FrameProfile>& frames() const { return frames_; }

 private:
  std::vector<cloth::FrameProfile> frames_;
  int framesOverBudget_ = 0;
};

// The q-quantile (0..1) of values, by the nearest-rank method; 0 for an empty list.
double quantile(std::vector<double> values, double q);

}  // namespace largesteps::engine
