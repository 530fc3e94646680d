#pragma once
// A per-frame CPU budget that is kept, not only counted. The adaptive stepper asks the budget
// before every attempt how large a step it may take and how many CG iterations the solve may
// spend, and after every attempt tells it what the attempt cost, so the budget learns what a
// step of this cloth costs (a fixed part for the forces, assembly, strain limiting and contact,
// and a part per CG iteration) while it runs.
//
// What it trades, in this order, when the frame would go over:
//   1. the solve's accuracy: the solve stops at its iteration allowance (never below
//      minimumIterations) whatever its error, a conjugate gradient cut short from a cold start,
//      which errs on the damped side (it minimises the energy norm of the error over a smaller
//      space, so it underestimates dv); the step's checks and strain limiting keep it sound
//      (a 1000 times stiffer sheet solved to 3 iterations a step stays within its bounds, tested);
//   2. subdivision: a step that failed only the stretch-change check is kept (strain limiting
//      has already taken its stretch back to the material's bound) instead of being halved, and
//      steps are widened, up to one frame, when the rest of the frame cannot be covered in the
//      steps the stepper asked for.
// What it never trades: a finite state, strain within StepperSettings::strainLimit, no
// particle inside an obstacle, no crossing. Steps rejected for those are retried as always,
// over the budget when need be, and the frame is reported over budget.
//
// Time comes from a BudgetClock: the CPU time of the calling thread by default, or a WorkClock
// that charges a fixed cost per attempt and per CG iteration, under which a budgeted run is
// reproducible bit for bit (tests, and runs a user wants to repeat exactly).

#include <cmath>
#include <memory>

namespace largesteps::cloth {

// What a cloth has done since it was made; the work clock turns it into milliseconds.
struct WorkDone {
  long attempts = 0;      // steps attempted, rejected ones included
  long cgIterations = 0;  // over all of them
};

class BudgetClock {
 public:
  virtual ~BudgetClock() = default;
  // Milliseconds since an arbitrary origin, never decreasing. `work` is the cloth's running
  // count (a clock that measures time ignores it).
  virtual double milliseconds(const WorkDone& work) = 0;
};

// CPU time of the calling thread (what the frame's budget is measured against).
class ThreadCpuClock final : public BudgetClock {
 public:
  double milliseconds(const WorkDone& work) override;
};

// Deterministic: msPerAttempt for each attempted step plus msPerIteration for each CG
// iteration.
class WorkClock final : public BudgetClock {
 public:
  WorkClock(double msPerAttempt, double msPerIteration)
      : msPerAttempt_(msPerAttempt), msPerIteration_(msPerIteration) {}
  double milliseconds(const WorkDone& work) override {
    return msPerAttempt_ * double(work.attempts) + msPerIteration_ * double(work.cgIterations);
  }

 private:
  double msPerAttempt_, msPerIteration_;
};

struct BudgetSettings {
  double budgetMs = 0.0;  // CPU ms per frame for this cloth; 0: no budget (the stepper as always)
  // Iterations every solve may take whatever the budget says (the floor of the accuracy traded;
  // the error estimate of the stopping rule needs errorDelay = 2 of them to exist).
  int minimumIterations = 3;
  // The plan holds back this many of the cost model's errors (its residual's root mean square,
  // StepCostModel::residualMs) for a clock whose readings scatter: on a shared machine an
  // attempt of the cape cost 15% more or less than the fit from one to the next, and a plan
  // that spent the whole budget went over on one frame in twelve. A work clock scatters not at
  // all and holds back nothing.
  double noiseMargin = 2.0;
};

// The cost model, learned online: an attempt costs fixedMs + iterationMs x its CG iterations.
// Fitted by least squares over the attempts so far, each weighted by forgetting^age, so that it
// follows a cloth whose cost changes (contact coming and going).
struct StepCostModel {
  static constexpr double kForgetting = 0.9;
  // Weighted sums of 1, k, k^2, cost and k cost (k: iterations); all zero before any attempt.
  double weight = 0.0, iterations = 0.0, iterationsSquared = 0.0, cost = 0.0, iterationCost = 0.0;
  double costSquared = 0.0;  // weighted sum of cost^2, for the fit's residual

  void learn(int attemptIterations, double attemptMs);
  bool trained() const { return weight > 0.0; }
  // The fit; while every attempt had the same count (no slope to fit), the cost is shared out
  // as if the fixed part were a third of it.
  double fixedMs() const;
  double iterationMs() const;
  // Weighted mean iterations per attempt.
  double typicalIterations() const { return weight > 0.0 ? iterations / weight : 0.0; }
  double predict(double attemptIterations) const {
    return fixedMs() + iterationMs() * attemptIterations;
  }
  // The root mean square of the attempts' costs about the fit, ms, with the same weights; zero
  // below rounding (a work clock's exact costs).
  double residualMs() const;
};

// What the budget allows the next attempt.
struct AttemptAllowance {
  double stepSize = 0.0;  // s, at least the stepper's own choice
  bool widened = false;   // larger than the stepper asked: a subdivision refused
  int iterations = 0;     // the most CG iterations the solve may take; 0: no cap
};

class FrameBudget {
 public:
  FrameBudget() = default;
  // `clock` is borrowed; null means the calling thread's CPU time.
  void setClock(BudgetClock* clock) { clock_ = clock; }
  const WorkDone& work() const { return work_; }
  // What the budget has learned an attempt costs (trained after the first timed attempt).
  const StepCostModel& model() const { return model_; }

  void beginFrame();
  double elapsedMs();  // since beginFrame
  // Before an attempt: `remaining` s of the frame are left to cover, the stepper wants a step
  // of `stepSize` (s), and no step may exceed `maxStep`.
  AttemptAllowance allowance(const BudgetSettings& settings, double remaining, double stepSize,
                             double maxStep);
  // When an attempt's solve is done, with its CG iterations: the work a WorkClock charges, so
  // that the checks after the solve see it spent.
  void solved(int iterations);
  // After the attempt, its checks included (call both for every attempt, in order): its cost
  // teaches the model.
  void attempted();
  // Whether covering `remaining` s in steps of `stepSize` still fits what is left of the budget
  // (asked before halving a step that failed only its stretch check).
  bool affords(const BudgetSettings& settings, double remaining, double stepSize);

 private:
  double now();
  // Steps of `stepSize` that cover `remaining` s (the last may be shorter).
  static double stepsToCover(double remaining, double stepSize) {
    return std::ceil(remaining / stepSize * (1.0 - 1e-9));
  }
  // What an attempt of the usual iteration count costs, ms.
  double typicalCostMs() const { return model_.predict(model_.typicalIterations()); }
  // What the plan holds back for the clock's scatter, ms (BudgetSettings::noiseMargin).
  double margin(const BudgetSettings& settings) const {
    return settings.noiseMargin * model_.residualMs();
  }
  // What is left of the frame's budget to plan with, ms.
  double leftMs(const BudgetSettings& settings) {
    return settings.budgetMs - elapsedMs() - margin(settings);
  }

  BudgetClock* clock_ = nullptr;
  ThreadCpuClock cpuClock_;
  WorkDone work_;
  StepCostModel model_;
  double frameStartMs_ = 0.0, attemptStartMs_ = 0.0;
  bool started_ = false;  // an attempt has been timed (the first pays for the solver's set-up)
  int lastIterations_ = 0;  // of the attempt solved last
};

}  // namespace largesteps::cloth
