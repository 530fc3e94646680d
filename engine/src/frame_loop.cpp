#include "largesteps/engine/frame_loop.h"

#include <stdexcept>

namespace largesteps::engine {

FrameLoop::FrameLoop(double framePeriod) : framePeriod_(framePeriod) {
  if (!(framePeriod > 0.0)) throw std::invalid_argument("frame period must be positive");
}

ClothComponent& FrameLoop::add(std::unique_ptr<ClothComponent> component) {
  components_.push_back(std::move(component));
  return *components_.back();
}

FrameRecord FrameLoop::tick() {
  FrameRecord record;
  ++frame_;
  record.frame = frame_;
  record.time = time();
  for (const auto& component : components_) {
    const cloth::FrameProfile profile = component->tick(framePeriod_);
    record.components.push_back({component.get(), profile, component->lastFrameOverBudget()});
  }
  return record;
}

}  // namespace largesteps::engine
