#pragma once
// What one step and one frame cost and did: filled on every step, read by the engine, the
// benchmarks and stats.csv. Stage times are wall-clock milliseconds; the frame also carries the
// CPU milliseconds of the calling thread, which its budget is measured against.

namespace largesteps::cloth {

enum class StepVerdict {
  Accepted,
  AcceptedAtFloor,        // failed a check at the smallest step size, accepted because finite
  RejectedStretch,        // a triangle's stretch changed by more than the limit
  RejectedNonFinite,      // the candidate state has a NaN or infinity
  RejectedOverstretched,  // a triangle's | |w| - 1 | exceeds StepperSettings::strainLimit
  RejectedSolveFailed,    // the linear solve did not converge
  RejectedNewContacts,    // particles moved into an obstacle: solved again, same size, with them
  RejectedCrossing,       // a triangle crossed another or a cloth edge went through an obstacle
  // Failed only the stretch-change check, and kept (strain-limited) because halving it would
  // break the frame's budget (frame_budget.h): a subdivision refused.
  AcceptedForBudget,
};

// A step the stepper keeps on its own terms (not one it took only because it was at the floor).
inline bool keptByChecks(StepVerdict verdict) {
  return verdict == StepVerdict::Accepted || verdict == StepVerdict::AcceptedForBudget;
}

struct StepProfile {
  double stepSize = 0.0;     // s
  double msForces = 0.0;     // element forces and Jacobians
  double msAssembly = 0.0;   // A and b
  double msSolve = 0.0;      // filtered PCG
  double msIntegrate = 0.0;  // the new state (the stepper's checks are not in any stage)
  double msLimit = 0.0;      // strain limiting of the candidate (strain_limiter.h)
  double msCollide = 0.0;    // contact detection, the contact terms and the crossing checks
  int cgIterations = 0;
  double cgResidual = 0.0;  // relative, at the end of the solve
  // The stopping rule's own measure at the end of the solve (the estimated relative error of dv,
  // or the relative residual): what the solve's accuracy actually was.
  double solveError = 0.0;
  bool solveConverged = true;
  // The frame budget's part: the iterations it allowed before the solve could stop at its
  // looser tolerance (0: no budget), and whether it made the step larger than the stepper asked.
  int budgetIterations = 0;
  bool widened = false;
  // Strain limiting: the candidate's largest strain | |w| / rest - 1 | before it, its sweeps,
  // and whether it kept its correction (it reverts one that did not reach the bounds).
  double strainBeforeLimit = 0.0;
  int limitSweeps = 0;
  bool strainLimited = false;
  // The candidate is within the material's strain bounds (or strain limiting is off).
  bool withinBounds = true;
  // Particles that entered an obstacle's margin (outside its shape) and were held from the
  // next step instead of solving this one again, because the budget could not pay for it.
  int contactsDeferred = 0;
  // Particles that ended inside an obstacle, put back and held from the next step instead of
  // solving this one again, for the same reason (ContactStage::holdInside).
  int contactsHeld = 0;
  double maxStretchChange = 0.0;  // largest | |w|new - |w|old | over triangles and directions
  StepVerdict verdict = StepVerdict::Accepted;
};

struct FrameProfile {
  int steps = 0;         // accepted steps (the frame's time was covered by these)
  int rejected = 0;      // steps thrown away and retried smaller
  int stepsAtFloor = 0;  // steps accepted at the floor despite a failed check
  bool failed = false;   // a step at the floor was refused; the frame stopped there
  int cgIterations = 0;  // over all attempted steps
  double cgResidualMax = 0.0;
  double msForces = 0.0, msAssembly = 0.0, msSolve = 0.0, msIntegrate = 0.0, msLimit = 0.0,
         msCollide = 0.0;
  int crossingRejections = 0;  // steps halved because something would have passed through
  // Contact at the end of the frame (contact.h): particles held by obstacles, cloth-cloth
  // springs, obstacle-edge springs, and particles inside an obstacle's shape (must be 0).
  int contacts = 0, selfContacts = 0, edgeContacts = 0, penetrations = 0;
  double msTotal = 0.0;       // wall-clock ms of the whole frame of this cloth
  double cpuMsTotal = 0.0;    // CPU ms of the calling thread over the frame
  double smallestStep = 0.0;  // s
  double maxStrain = 0.0;     // largest | |w| - 1 | after the frame, over triangles and u, v
  // Strain limiting: accepted steps whose candidate it had to correct, and the largest strain
  // it found before correcting (| |w| / rest - 1 |, over the frame's accepted steps).
  int strainLimitedSteps = 0;
  double strainBeforeLimitMax = 0.0;

  // The budget (frame_budget.h): what the frame was given and what it cost by the budget's
  // clock (ms; 0 without a budget), and what it gave up to keep it: the loosest solve it
  // accepted (the largest solveError of its accepted steps), and the subdivisions it refused
  // (steps widened beyond the stepper's size, and steps kept that failed their stretch check).
  double budgetMs = 0.0;
  double budgetMsUsed = 0.0;
  bool overBudget = false;
  double solveErrorMax = 0.0;
  int subdivisionsRefused = 0;
  // Attempts thrown away for what the budget never trades (a non-finite or overstretched state,
  // a failed solve, particles entering an obstacle, a crossing, a strain that limiting could
  // not bring within the material's bounds): the reasons a budgeted frame may go over.
  int forcedRetries = 0;
  // Accepted steps whose new contacts were held from the next step instead of solved again
  // (contact_stage.h: check's deferIfOutside, holdInside): the budget's cheaper fix in place of
  // a re-solve.
  int contactSolvesRefused = 0;
  // Of those, the particles found inside an obstacle and put back (ContactStage::holdInside).
  int particlesPutBack = 0;
  // The tightest iteration cap the budget gave any of the frame's solves (0: none capped).
  int iterationCap = 0;

  void add(const StepProfile& step);
};

}  // namespace largesteps::cloth
