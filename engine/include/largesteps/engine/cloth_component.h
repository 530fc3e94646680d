#pragma once
// A cloth in the engine's frame loop: a named cloth::Cloth, the pins that attach it to rigid
// bodies, and the count of its frames over their CPU budget. The budget itself is the cloth's
// (ClothSettings::budget, kept by its stepper: frame_budget.h).

#include <memory>
#include <string>

#include "largesteps/cloth/cloth.h"
#include "largesteps/engine/body_attachments.h"

namespace largesteps::engine {

class ClothComponent {
 public:
  ClothComponent(std::string name, std::unique_ptr<cloth::Cloth> cloth);

  // Advances the cloth by exactly one frame and records the frame against the budget. With a
  // world, the attached pins first follow their bodies over the frame [time, time + period].
  cloth::FrameProfile tick(double framePeriod, const PhysicsWorld* world = nullptr,
                           double time = 0.0);

  BodyAttachments& attachments() { return attachments_; }

  const std::string& name() const { return name_; }
  cloth::Cloth& cloth() { return *cloth_; }
  const cloth::Cloth& cloth() const { return *cloth_; }
  double budgetMs() const { return cloth_->settings().budget.budgetMs; }  // 0: no budget
  void setBudgetMs(double budgetMs) { cloth_->setBudgetMs(budgetMs); }
  bool lastFrameOverBudget() const { return lastFrameOverBudget_; }
  int framesOverBudget() const { return framesOverBudget_; }
  // The budget counts of a run continued from a snapshot (scene_snapshot.h).
  void restoreBudgetCounts(int framesOverBudget, bool lastFrameOverBudget) {
    framesOverBudget_ = framesOverBudget;
    lastFrameOverBudget_ = lastFrameOverBudget;
  }

 private:
  std::string name_;
  std::unique_ptr<cloth::Cloth> cloth_;
  BodyAttachments attachments_;
  bool lastFrameOverBudget_ = false;
  int framesOverBudget_ = 0;
};

}  // namespace largesteps::engine
