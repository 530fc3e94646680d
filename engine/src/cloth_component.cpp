#include "largesteps/engine/cloth_component.h"

namespace largesteps::engine {

ClothComponent::ClothComponent(std::string name, std::unique_ptr<cloth::Cloth> cloth)
    : name_(std::move(name)), cloth_(std::move(cloth)) {}

cloth::FrameProfile ClothComponent::tick(double framePeriod, const PhysicsWorld* world,
                                         double time) {
  if (world != nullptr)
    attachments_.update(*cloth_, *world, time, framePeriod);
  const cloth::FrameProfile profile = cloth_->advance(framePeriod);
  lastFrameOverBudget_ = profile.overBudget;
  if (lastFrameOverBudget_) ++framesOverBudget_;
  return profile;
}

}  // namespace largesteps::engine
