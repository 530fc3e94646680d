#include "largesteps/cloth/adaptive_stepper.h"

#include <algorithm>
#include <cmath>

#include "largesteps/cloth/force_model.h"
#include "largesteps/cloth/stage_timer.h"

namespace largesteps::cloth {

void StretchMeasure::measure(const ClothAsset& asset, const Vector& positions) {
  const auto& triangles = asset.triangles();
  stretch.resize(2 * triangles.size());
  maxStrain = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto [wu, wv] = deformationGradient(triangles[t], positions);
    stretch[2 * t] = wu.norm();
    stretch[2 * t + 1] = wv.norm();
    // Written so that a NaN stretch makes maxStrain NaN rather than being skipped by max().
    const double strain =
        std::max(std::abs(stretch[2 * t] - 1.0), std::abs(stretch[2 * t + 1] - 1.0));
    maxStrain = (strain > maxStrain || std::isnan(strain)) ? strain : maxStrain;
  }
}

double StretchMeasure::maxChangeFrom(const StretchMeasure& before) const {
  double change = 0.0;
  for (std::size_t k = 0; k < stretch.size(); ++k) {
    const double difference = std::abs(stretch[k] - before.stretch[k]);
    change = (difference > change || std::isnan(difference)) ? difference : change;
  }
  return change;
}

namespace {

// How many times the stepper's own step size the budget may take in one step (see coverFrame).
constexpr double kBudgetWidening = 4.0;

bool allFinite(const ClothState& state) {
  return state.positions.allFinite() && state.velocities.allFinite();
}

// The same inputs with other solver settings (the budget's allowance for one attempt).
StepInputs withSolver(const StepInputs& inputs, const PcgSettings& solver) {
  return StepInputs{inputs.asset,       inputs.forces,      inputs.masses,
                    inputs.externalForce, inputs.constraints, inputs.positionCorrection,
                    solver,             inputs.threads,     inputs.contacts,
                    inputs.air,         inputs.strainBounds};
}

void advanceAnchors(std::vector<ParticleConstraint>& constraints, double stepSize) {
  for (ParticleConstraint& constraint : constraints) {
    constraint.anchor += stepSize * constraint.anchorVelocity;
  }
}

}  // namespace

FrameProfile AdaptiveStepper::advance(Integrator& integrator, const StepInputs& inputs,
                                      const StepperSettings& settings, double frameDuration,
                                      std::vector<ParticleConstraint>& constraints,
                                      ClothState& state, const StepperContext& context) {
  FrameProfile frame;
  {
    // Timed in this scope so that the times are in `frame` before it is returned.
    StageTimer frameTimer(frame.msTotal);
    CpuTimer frameCpuTimer(frame.cpuMsTotal);
    if (context.budget != nullptr)
      context.budget->beginFrame();
    coverFrame(integrator, inputs, settings, frameDuration, constraints, state, context, frame);
    if (context.budget != nullptr && context.budgetSettings != nullptr &&
        context.budgetSettings->budgetMs > 0.0) {
      frame.budgetMs = context.budgetSettings->budgetMs;
      frame.budgetMsUsed = context.budget->elapsedMs();
      // A frame that spent exactly its budget (a work clock's sums round either way) kept it.
      frame.overBudget = frame.budgetMsUsed > frame.budgetMs * (1.0 + 1e-9);
    }
  }
  return frame;
}

void AdaptiveStepper::limitStrain(const StepInputs& attempt,
                                  const std::vector<ParticleConstraint>& constraints,
                                  std::size_t userConstraints, const StepperSettings& settings,
                                  double h, StepProfile& step) {
  if (!attempt.strainBounds.active())
    return;
  StageTimer timer(step.msLimit);
  // The contact stage puts the contacts' constraints after the user's (contact_stage.h).
  // The attempt's moves, for the bodies that follow their contacts (ContactStage::accept);
  // gathered only where a contact lies on such a body.
  Vector* moves = nullptr;
  if (attempt.contactsMoveBodies != nullptr) {
    if (!limiterMovesGathered_)
      limiterMoves_.setZero(candidate_.positions.size());
    limiterMovesGathered_ = true;
    moves = &limiterMoves_;
  }
  const StrainLimitResult result = limiter_.apply(
      attempt.asset, attempt.masses, constraints, userConstraints, attempt.contactsMoveBodies,
      attempt.strainBounds, settings.strainLimiting, attempt.forces.stretch.restU,
      attempt.forces.stretch.restV, h, candidate_, moves);
  step.strainBeforeLimit = std::max(step.strainBeforeLimit, result.strainBefore);
  step.limitSweeps = result.sweeps;
  step.strainLimited = result.sweeps > 0 && !result.reverted;
  step.withinBounds = !result.reverted;
}

ContactStage::Outcome AdaptiveStepper::holdInside(
    ContactStage& contacts, const StepInputs& attempt, std::size_t userConstraints,
    const ContactSettings& contactSettings, const StepperSettings& settings,
    const ClothState& start, double h, int round, StepProfile& step) {
  held_ = attempt.constraints;
  int count = 0;
  {
    StageTimer timer(step.msCollide);
    count = contacts.holdInside(candidate_, held_);
  }
  // Putting particles back stretches their triangles; the limiter takes that back, holding
  // them out of the obstacle as it holds the attempt's contacts.
  limitStrain(attempt, held_, userConstraints, settings, h, step);
  after_.measure(attempt.asset, candidate_.positions);
  if (!step.withinBounds || after_.maxStrain > settings.strainLimit)
    return contacts.solveAgainWithEntering(contactSettings, round);
  ContactStage::Outcome outcome = ContactStage::Outcome::Clear;
  {
    StageTimer timer(step.msCollide);
    outcome = contacts.check(attempt, contactSettings, start, candidate_, h, round, true);
    step.contactsDeferred = contacts.deferredCount();
  }
  if (outcome == ContactStage::Outcome::Clear)
    step.contactsHeld = count;
  // Still inside, or an edge through the obstacle: solved again with them, as without a budget
  // (a NewContacts outcome already holds them).
  if (outcome == ContactStage::Outcome::Inside || outcome == ContactStage::Outcome::Crossing)
    return contacts.solveAgainWithEntering(contactSettings, round);
  return outcome;
}

void AdaptiveStepper::coverFrame(Integrator& integrator, const StepInputs& inputs,
                                 const StepperSettings& settings, double frameDuration,
                                 std::vector<ParticleConstraint>& constraints, ClothState& state,
                                 const StepperContext& context, FrameProfile& frame) {
  ContactStage* contacts = context.contacts;
  const ContactSettings* contactSettings = context.contactSettings;
  FrameBudget* budget = context.budget;
  const BudgetSettings noBudget;
  const BudgetSettings& budgetSettings =
      context.budgetSettings != nullptr ? *context.budgetSettings : noBudget;
  const double maxStep =
      settings.maxStepSize > 0.0 ? std::min(settings.maxStepSize, frameDuration) : frameDuration;
  const double floor = maxStep / std::ldexp(1.0, settings.maxHalvings);
  if (!(state.nextStepSize > 0.0) || state.nextStepSize > maxStep)
    state.nextStepSize = maxStep;
  if (!settings.adaptive)
    state.nextStepSize = maxStep;

  before_.measure(inputs.asset, state.positions);
  // Contact detection at an accepted state is timed into the next attempt's collide stage.
  double pendingCollideMs = 0.0;
  if (contacts != nullptr) {
    StageTimer timer(pendingCollideMs);
    contacts->detect(inputs, *contactSettings, state);
  }
  int contactRound = 0;
  double remaining = frameDuration;
  // No step is shorter than the floor, not even the last of a frame: the targets of pins and
  // contacts and the contact springs' stiffness m/h^2 divide by the step size, and a last step
  // of 8e-8 s (what steps halved from a remainder left of a frame) threw a hammock's box and
  // cloth apart. Less than a billionth of the frame left over is rounding.
  const double sliver = 1e-9 * frameDuration;
  // The budget widens steps at most to half of the last one this frame threw away: the wider
  // step would meet the same crossing or the same violent stretch again, and each retry halves
  // the widest size it may try, down to the stepper's own.
  double widestStep = maxStep;
  double attemptSize = 0.0;  // the last attempt's size, which a new contact round repeats
  while (remaining > 0.0) {
    // Plan: the stepper's size, then what the budget allows.
    double h = std::min(state.nextStepSize, remaining);
    // A step the stepper planned at the floor is at the floor even when it takes in what is
    // left of the frame below: with two floors left, a step of one floor that took in the other
    // was never at the floor, so halving it gave it back the same size and a crossing that held
    // at that size looped for ever (a sheet on a blade's rim, at 16x16).
    const bool plannedAtFloor = h <= floor * (1.0 + 1e-12);
    // Never leave less than the smallest step for a last one: take it into this one.
    if (remaining - h < floor * (1.0 - 1e-12))
      h = remaining;
    // A new contact round takes the same step again, now holding the new contacts.
    if (contactRound > 0)
      h = attemptSize;
    StepProfile step;
    limiterMovesGathered_ = false;
    attemptSolver_ = inputs.solver;
    // The budget trades nothing while the cloth is within reach of a body it pushes: that
    // coupling is explicit, once a step, and its accurate solves and small steps are what keep
    // it stable (under a budget every frame overran, capped solves and wide steps let the
    // hammock's box through the cloth to the ground). Such a frame goes over and says so.
    const bool trading = budget != nullptr && settings.adaptive &&
                         !(contacts != nullptr && contacts->nearPushedBody());
    if (trading) {
      // Nor more than kBudgetWidening times the stepper's own size: a 250 ms hitch of the cape
      // tried in one step (7.5 of its frames) met new contacts three times and then a crossing,
      // five solves thrown away, where two steps of 125 ms pass.
      const double widest = std::min({maxStep, widestStep, kBudgetWidening * h});
      const AttemptAllowance allowance = budget->allowance(budgetSettings, remaining, h, widest);
      const double wide = allowance.stepSize;
      if (allowance.widened && contactRound == 0 && wide > h) {
        h = remaining - wide < floor ? remaining : wide;
        step.widened = true;
      }
      attemptSolver_.budgetIterations = allowance.iterations;
      step.budgetIterations = allowance.iterations;
    }
    attemptSize = h;
    step.stepSize = h;
    step.msCollide = pendingCollideMs;
    pendingCollideMs = 0.0;

    // Solve.
    const StepInputs plain = withSolver(inputs, attemptSolver_);
    const StretchMeasure* reference = &before_;
    double inputsMs = 0.0;
    const StepInputs attempt = [&] {
      if (contacts == nullptr)
        return plain;
      StageTimer timer(inputsMs);
      return contacts->inputsFor(plain, *contactSettings, state, h);
    }();
    step.msCollide += inputsMs;
    integrator.step(attempt, state, h, candidate_, step);
    if (budget != nullptr)
      budget->solved(step.cgIterations);
    if (contacts != nullptr && attempt.positionCorrection.squaredNorm() > 0.0) {
      // The position correction y is a deliberate displacement (contacts put back at the
      // thickness, close pairs pushed apart), not a sign of instability, and it does not shrink
      // with the step: halving for it only drove contact scenes to the smallest step. The
      // change is measured from x0 + y, so it is what the step itself did. Not while the cloth
      // pushes a dynamic body: the small steps the full check asks for there are what keeps
      // the explicit coupling stable (the hammock's box was thrown without them).
      if (!contacts->pushesBodies()) {
        corrected_ = state.positions + attempt.positionCorrection;
        correctedStretch_.measure(inputs.asset, corrected_);
        reference = &correctedStretch_;
      }
    }

    // Measure, limit, then check.
    const bool finite = allFinite(candidate_);
    if (finite) {
      // The stretch change is what the solve did. Strain limiting's displacement is deliberate,
      // like y, and it does not shrink with the step: where y lifts contacts out and stretches
      // their triangles past the bound, the limiter takes that stretch back on every attempt,
      // and measured after it the change stayed at 0.10 down to the smallest step (drape-sphere
      // at 128x128 halved to the floor, 12.8 steps a frame).
      after_.measure(inputs.asset, candidate_.positions);
      step.maxStretchChange = after_.maxChangeFrom(*reference);
      limitStrain(attempt, attempt.constraints, inputs.constraints.size(), settings, h, step);
      // What is kept, for the strain limit and the next step's reference.
      if (step.strainLimited)
        after_.measure(inputs.asset, candidate_.positions);
    }
    // (A step planned at the floor and widened by the budget is not.)
    const bool atFloor = h <= floor * (1.0 + 1e-12) ||
                         (plannedAtFloor && h < 2.0 * floor * (1.0 + 1e-12));
    if (!finite || !allFinite(candidate_)) {
      step.verdict = StepVerdict::RejectedNonFinite;
    } else if (after_.maxStrain > settings.strainLimit) {
      step.verdict = StepVerdict::RejectedOverstretched;
    } else if (!settings.adaptive) {
      step.verdict = StepVerdict::Accepted;  // fixed steps: only non-finite states are refused
    } else if (!step.solveConverged) {
      step.verdict = StepVerdict::RejectedSolveFailed;
    } else if (step.maxStretchChange > settings.stretchChangeLimit) {
      step.verdict = StepVerdict::RejectedStretch;
    } else {
      step.verdict = StepVerdict::Accepted;
    }
    // The budget keeps a step that failed only its stretch check when the halved steps would
    // not fit, if strain limiting has taken its strain back within the material's bounds (one
    // it could not bring back is halved, whatever the budget: the bounds are never traded), and
    // before contact is checked: contact is never traded either.
    if (step.verdict == StepVerdict::RejectedStretch && trading && !atFloor &&
        !budget->affords(budgetSettings, remaining, std::max(h / 2.0, floor))) {
      if (step.withinBounds)
        step.verdict = StepVerdict::AcceptedForBudget;
      else
        ++frame.forcedRetries;
    }
    if (contacts != nullptr && keptByChecks(step.verdict)) {
      ContactStage::Outcome outcome = ContactStage::Outcome::Clear;
      {
        StageTimer timer(step.msCollide);
        // A budget that cannot pay for this step again takes the cheaper fixes: particles that
        // only entered an obstacle's margin are held from the next step, and those that ended
        // shallowly inside are put back and held (contact_stage.h).
        const bool tight = trading && !budget->affords(budgetSettings, remaining, h);
        outcome = contacts->check(inputs, *contactSettings, state, candidate_, h, contactRound,
                                  tight);
        step.contactsDeferred = contacts->deferredCount();
      }
      if (outcome == ContactStage::Outcome::Inside)
        outcome = holdInside(*contacts, attempt, inputs.constraints.size(), *contactSettings,
                             settings, state, h, contactRound, step);
      if (outcome == ContactStage::Outcome::NewContacts) {
        // Same size again, now holding the particles that would have entered an obstacle.
        step.verdict = StepVerdict::RejectedNewContacts;
        frame.add(step);
        if (budget != nullptr)
          budget->attempted();
        ++contactRound;
        continue;
      }
      if (outcome == ContactStage::Outcome::Crossing && settings.adaptive)
        step.verdict = StepVerdict::RejectedCrossing;
    }
    if (budget != nullptr)
      budget->attempted();

    // Decide.
    const bool accepted = keptByChecks(step.verdict);
    if (!accepted && !atFloor && settings.adaptive) {
      frame.add(step);
      widestStep = std::max(h / 2.0, floor);
      state.nextStepSize = widestStep;
      state.goodStepsInARow = 0;
      contactRound = 0;
      if (contacts != nullptr)
        contacts->discardAttempt();
      continue;
    }
    if (step.verdict == StepVerdict::RejectedNonFinite ||
        step.verdict == StepVerdict::RejectedOverstretched) {
      // Nothing non-finite or wildly stretched is ever written: keep the last good positions,
      // stop the motion.
      frame.add(step);
      frame.failed = true;
      state.velocities.setZero();
      state.lastVelocityChange.setZero();
      break;
    }
    const bool passedChecks = step.verdict == StepVerdict::Accepted;
    if (!accepted)
      step.verdict = StepVerdict::AcceptedAtFloor;
    if (contacts != nullptr) {
      StageTimer timer(step.msCollide);
      contacts->accept(inputs, *contactSettings, state, candidate_, h,
                       limiterMovesGathered_ ? &limiterMoves_ : nullptr);
    }
    frame.add(step);
    contactRound = 0;
    // The stepper's size for what follows: a widened step that passed its checks showed the
    // larger size works; one kept for the budget asks for half its size, as a rejection would.
    double nextSize = state.nextStepSize;
    if (step.widened && passedChecks)
      nextSize = h;
    if (step.verdict == StepVerdict::AcceptedForBudget)
      nextSize = std::max(h / 2.0, floor);
    std::swap(state, candidate_);
    state.nextStepSize = nextSize;
    // Only a step that passed its checks argues for a larger step.
    state.goodStepsInARow = passedChecks ? candidate_.goodStepsInARow + 1 : 0;
    std::swap(before_, after_);
    advanceAnchors(constraints, h);
    remaining -= h;
    if (remaining < sliver)
      remaining = 0.0;
    if (contacts != nullptr && remaining > 0.0) {
      StageTimer timer(pendingCollideMs);
      contacts->detect(inputs, *contactSettings, state);
    }
    if (settings.adaptive && state.goodStepsInARow >= settings.growAfter &&
        state.nextStepSize < maxStep) {
      state.nextStepSize = std::min(2.0 * state.nextStepSize, maxStep);
      state.goodStepsInARow = 0;
    }
  }
  frame.maxStrain = before_.maxStrain;
}

}  // namespace largesteps::cloth
