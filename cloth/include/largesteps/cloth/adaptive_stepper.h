#pragma once
// Advances a cloth by one frame in steps of at most one frame (the paper's section 6).
// Instability shows almost only as a large change of stretch, so every candidate step is
// checked: if any triangle's stretch |wu| or |wv| changed by more than the limit, or the state
// is not finite, or the solve failed, the candidate is thrown away and the step is retried at
// half the size. After a run of good steps the size doubles again, up to the maximum.
//
// A candidate that is not finite, or stretches any triangle beyond strainLimit, is refused
// outright: such a state is never written.
//
// The floor: the step size never goes below maxStepSize / 2^maxHalvings. A candidate that fails
// its checks at the floor is still accepted when it is finite and within strainLimit (counted
// in FrameProfile::stepsAtFloor, so a run shows it); a refused one at the floor is never
// written: the frame stops there, the state stays at the last good step with its velocities
// zeroed, and FrameProfile::failed is set.
//
// With a contact stage (contact_stage.h), every attempt gets its contact constraints, y and
// springs from it; a candidate that moved particles into an obstacle is solved again at the
// same size with them (up to ContactSettings::maxContactRounds times), and one that would let
// a triangle cross another or a cloth edge pass through an obstacle is rejected and halved.
//
// An attempt, stage by stage:
//   plan      the frame budget (frame_budget.h), if any, sets the step size and the solve's
//             iteration allowance;
//   solve     the integrator's step (forces, assembly, solve, integrate), and the stretch
//             change it made (from x0, or from x0 + y with contacts);
//   limit     strain limiting takes every triangle's stretch back to the material's bound
//             (strain_limiter.h), before the other checks, so they see what would be kept; its
//             displacement, like y, is deliberate and not part of the stretch change, which
//             must shrink with the step for halving to help;
//   check     finite, within strainLimit, solved, the stretch change, then contact;
//   decide    accept, solve again with new contacts, or halve; a step that failed only the
//             stretch-change check is kept instead of halved when the budget cannot pay for
//             the smaller steps (StepVerdict::AcceptedForBudget).

#include <vector>

#include "largesteps/cloth/contact_stage.h"
#include "largesteps/cloth/frame_budget.h"
#include "largesteps/cloth/integrator.h"
#include "largesteps/cloth/strain_limiter.h"

namespace largesteps::cloth {

struct StepperSettings {
  double maxStepSize = 0.0;  // s; 0 means one frame
  // Largest accepted change of any triangle's stretch |wu| or |wv| in one step (dimensionless).
  // Measured on hanging-sheet 32x32 at 30 fps (README, "Adaptive steps"): 0.05 leaves the
  // gentle swing at one step per frame and catches the violent starts.
  double stretchChangeLimit = 0.05;
  // Largest | |w| - 1 | any state may have (dimensionless): beyond it a triangle is stretched
  // to more than twice its rest length, which no cloth survives; such a state is refused like
  // a non-finite one, whatever the step size.
  double strainLimit = 1.0;
  int maxHalvings = 10;  // floor = maxStepSize / 1024
  int growAfter = 4;     // good steps in a row before the step size doubles
  // false: fixed steps of maxStepSize with no retries, for comparisons; every step that is
  // finite and within strainLimit is accepted, any other fails the frame as at the floor.
  bool adaptive = true;
  StrainLimitSettings strainLimiting;
};

// Per-triangle stretch (|wu|, |wv|) of a state, and the largest strain | |w| - 1 |.
struct StretchMeasure {
  std::vector<double> stretch;  // (2 x triangles)
  double maxStrain = 0.0;
  void measure(const ClothAsset& asset, const Vector& positions);
  double maxChangeFrom(const StretchMeasure& before) const;
};

// What a frame of the stepper works with besides the integrator and the state. Borrowed.
struct StepperContext {
  // Contact (null: none); contactSettings must be given with it.
  ContactStage* contacts = nullptr;
  const ContactSettings* contactSettings = nullptr;
  // The frame budget and its settings (null: no budget). The budget is timed and learns on
  // every frame, also with budgetMs 0, so a budget set later starts with a trained model.
  FrameBudget* budget = nullptr;
  const BudgetSettings* budgetSettings = nullptr;
};

class AdaptiveStepper {
 public:
  FrameProfile advance(Integrator& integrator, const StepInputs& inputs,
                       const StepperSettings& settings, double frameDuration,
                       std::vector<ParticleConstraint>& constraints, ClothState& state,
                       const StepperContext& context = {});

 private:
  void coverFrame(Integrator& integrator, const StepInputs& inputs, const StepperSettings& settings,
                  double frameDuration, std::vector<ParticleConstraint>& constraints,
                  ClothState& state, const StepperContext& context, FrameProfile& frame);
  // The limit stage: strain-limits candidate_ after a step of h; the first `userConstraints` of
  // the attempt's constraints are the user's, the rest contacts.
  void limitStrain(const StepInputs& attempt, const std::vector<ParticleConstraint>& constraints,
                   std::size_t userConstraints, const StepperSettings& settings, double h,
                   StepProfile& step);
  // The budget's cheaper fix after the contact check found particles inside an obstacle
  // (ContactStage::Outcome::Inside): they are put back and held, the strain is limited again
  // around them, and candidate_ is checked once more; returns that check's outcome, or a
  // re-solve (or rejection) when the fixed candidate would not do.
  ContactStage::Outcome holdInside(ContactStage& contacts, const StepInputs& attempt,
                                   std::size_t userConstraints, const ContactSettings& contactSettings,
                                   const StepperSettings& settings, const ClothState& start,
                                   double h, int round, StepProfile& step);

  ClothState candidate_;
  StretchMeasure before_, after_;
  Vector corrected_;                  // x0 + y of the attempt
  StretchMeasure correctedStretch_;   // its stretch, what a step with contact is measured from
  StrainLimiter limiter_;
  // What the limiter moved each particle by in the attempt, gathered where it moved contacts
  // on a body the cloth pushes (StepInputs::contactsMoveBodies).
  Vector limiterMoves_;
  bool limiterMovesGathered_ = false;
  PcgSettings attemptSolver_;         // the solver settings with the budget's allowance
  std::vector<ParticleConstraint> held_;  // the attempt's constraints and those holdInside adds
};

}  // namespace largesteps::cloth
