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

bool allFinite(const ClothState& state) {
  return state.positions.allFinite() && state.velocities.allFinite();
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
                                      ClothState& state, ContactStage* contacts,
                                      const ContactSettings* contactSettings) {
  FrameProfile frame;
  {
    // Timed in this scope so that the times are in `frame` before it is returned.
    StageTimer frameTimer(frame.msTotal);
    CpuTimer frameCpuTimer(frame.cpuMsTotal);
    coverFrame(integrator, inputs, settings, frameDuration, constraints, state, contacts,
               contactSettings, frame);
  }
  return frame;
}

void AdaptiveStepper::coverFrame(Integrator& integrator, const StepInputs& inputs,
                                 const StepperSettings& settings, double frameDuration,
                                 std::vector<ParticleConstraint>& constraints, ClothState& state,
                                 ContactStage* contacts, const ContactSettings* contactSettings,
                                 FrameProfile& frame) {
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
  while (remaining > 0.0) {
    double h = std::min(state.nextStepSize, remaining);
    // Do not leave a sliver of the frame for a last tiny step.
    if (remaining - h < 1e-9 * frameDuration)
      h = remaining;

    StepProfile step;
    step.stepSize = h;
    step.msCollide = pendingCollideMs;
    pendingCollideMs = 0.0;
    const StretchMeasure* reference = &before_;
    if (contacts != nullptr) {
      double inputsMs = 0.0;
      StepInputs attempt = [&] {
        StageTimer timer(inputsMs);
        return contacts->inputsFor(inputs, *contactSettings, state, h);
      }();
      step.msCollide += inputsMs;
      integrator.step(attempt, state, h, candidate_, step);
      // The position correction y is a deliberate displacement (contacts put back at the
      // thickness, close pairs pushed apart), not a sign of instability, and it does not shrink
      // with the step: halving for it only drove contact scenes to the smallest step. The
      // change is measured from x0 + y, so it is what the step itself did. Not while the cloth
      // pushes a dynamic body: the small steps the full check asks for there are what keeps
      // the explicit coupling stable (the hammock's box was thrown without them).
      if (!contacts->pushesBodies() && attempt.positionCorrection.squaredNorm() > 0.0) {
        corrected_ = state.positions + attempt.positionCorrection;
        correctedStretch_.measure(inputs.asset, corrected_);
        reference = &correctedStretch_;
      }
    } else {
      integrator.step(inputs, state, h, candidate_, step);
    }
    const bool finite = allFinite(candidate_);
    if (finite) {
      after_.measure(inputs.asset, candidate_.positions);
      step.maxStretchChange = after_.maxChangeFrom(*reference);
    }
    const bool atFloor = h <= floor * (1.0 + 1e-12);
    if (!finite) {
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
    if (contacts != nullptr && step.verdict == StepVerdict::Accepted) {
      ContactStage::Outcome outcome = ContactStage::Outcome::Clear;
      {
        StageTimer timer(step.msCollide);
        outcome = contacts->check(inputs, *contactSettings, state, candidate_, h, contactRound);
      }
      if (outcome == ContactStage::Outcome::NewContacts) {
        // Same size again, now holding the particles that would have entered an obstacle.
        step.verdict = StepVerdict::RejectedNewContacts;
        frame.add(step);
        ++contactRound;
        continue;
      }
      if (outcome == ContactStage::Outcome::Crossing && settings.adaptive)
        step.verdict = StepVerdict::RejectedCrossing;
    }

    if (step.verdict != StepVerdict::Accepted && !atFloor && settings.adaptive) {
      frame.add(step);
      state.nextStepSize = std::max(h / 2.0, floor);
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
    if (!passedChecks)
      step.verdict = StepVerdict::AcceptedAtFloor;
    if (contacts != nullptr) {
      StageTimer timer(step.msCollide);
      contacts->accept(inputs, *contactSettings, state, candidate_, h);
    }
    frame.add(step);
    contactRound = 0;
    const double goodSize = state.nextStepSize;
    std::swap(state, candidate_);
    state.nextStepSize = goodSize;
    // Only a step that passed its checks argues for a larger step.
    state.goodStepsInARow = passedChecks ? candidate_.goodStepsInARow + 1 : 0;
    std::swap(before_, after_);
    advanceAnchors(constraints, h);
    remaining -= h;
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
