#include "largesteps/cloth/step_profile.h"

#include <algorithm>

namespace largesteps::cloth {

void FrameProfile::add(const StepProfile& step) {
  msForces += step.msForces;
  msAssembly += step.msAssembly;
  msSolve += step.msSolve;
  msIntegrate += step.msIntegrate;
  msLimit += step.msLimit;
  msCollide += step.msCollide;
  if (step.verdict == StepVerdict::RejectedCrossing)
    ++crossingRejections;
  cgIterations += step.cgIterations;
  if (step.budgetIterations > 0)
    iterationCap = iterationCap == 0 ? step.budgetIterations
                                     : std::min(iterationCap, step.budgetIterations);
  cgResidualMax = std::max(cgResidualMax, step.cgResidual);
  switch (step.verdict) {
    case StepVerdict::AcceptedAtFloor:
      ++stepsAtFloor;
      [[fallthrough]];
    case StepVerdict::AcceptedForBudget:
    case StepVerdict::Accepted:
      ++steps;
      smallestStep = (steps == 1) ? step.stepSize : std::min(smallestStep, step.stepSize);
      solveErrorMax = std::max(solveErrorMax, step.solveError);
      if (step.strainLimited) {
        ++strainLimitedSteps;
        strainBeforeLimitMax = std::max(strainBeforeLimitMax, step.strainBeforeLimit);
      }
      if (step.verdict == StepVerdict::AcceptedForBudget || step.widened)
        ++subdivisionsRefused;
      contactSolvesRefused += step.contactsDeferred > 0 || step.contactsHeld > 0 ? 1 : 0;
      particlesPutBack += step.contactsHeld;
      break;
    case StepVerdict::RejectedStretch:
      ++rejected;
      break;
    case StepVerdict::RejectedNonFinite:
    case StepVerdict::RejectedOverstretched:
    case StepVerdict::RejectedSolveFailed:
    case StepVerdict::RejectedNewContacts:
    case StepVerdict::RejectedCrossing:
      ++rejected;
      ++forcedRetries;
      break;
  }
}

}  // namespace largesteps::cloth
