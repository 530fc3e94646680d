#include "largesteps/engine/frame_loop.h"

#include <stdexcept>

#include "largesteps/engine/physics_world.h"

namespace largesteps::engine {

FrameLoop::FrameLoop(double framePeriod) : framePeriod_(framePeriod) {
  if (!(framePeriod > 0.0)) throw std::invalid_argument("frame period must be positive");
}

ClothComponent& FrameLoop::add(std::unique_ptr<ClothComponent> component) {
  components_.push_back(std::move(component));
  return *components_.back();
}

void FrameLoop::resumeAt(int frame) {
  if (frame < 0) throw std::invalid_argument("frame loop: cannot resume at a negative frame");
  frame_ = frame;
}

FrameRecord FrameLoop::tick() {
  FrameRecord record;
  const double start = time();
  if (world_ != nullptr)
    world_->beginFrame(start, framePeriod_);
  for (const auto& component : components_) {
    const cloth::FrameProfile profile = component->tick(framePeriod_, world_, start);
    record.components.push_back({component.get(), profile, component->lastFrameOverBudget()});
  }
  if (world_ != nullptr)
    world_->endFrame(start, framePeriod_);
  ++frame_;
  record.frame = frame_;
  record.time = time();
  return record;
}

}  // namespace largesteps::engine
