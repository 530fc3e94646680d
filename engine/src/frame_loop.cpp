#include "largesteps/engine/frame_loop.h"

#include <cmath>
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

void FrameLoop::setHitch(int frame, double seconds) {
  if (frame < 1) throw std::invalid_argument("frame loop: a hitch needs a frame of 1 or more");
  if (!(seconds > 0.0) || !std::isfinite(seconds))
    throw std::invalid_argument("frame loop: a hitch needs a positive, finite length");
  hitches_[frame] = seconds;
}

double FrameLoop::frameLength(int frame) const {
  const auto hitch = hitches_.find(frame);
  return hitch != hitches_.end() ? hitch->second : framePeriod_;
}

double FrameLoop::time() const {
  // Without hitches this is frame x period exactly, as it always was.
  double time = frame_ * framePeriod_;
  for (const auto& [frame, seconds] : hitches_) {
    if (frame <= frame_) time += seconds - framePeriod_;
  }
  return time;
}

FrameRecord FrameLoop::tick() {
  FrameRecord record;
  const double start = time();
  const double length = frameLength(frame_ + 1);
  if (world_ != nullptr)
    world_->beginFrame(start, length);
  for (const auto& component : components_) {
    const cloth::FrameProfile profile = component->tick(length, world_, start);
    record.components.push_back({component.get(), profile, component->lastFrameOverBudget()});
  }
  if (world_ != nullptr)
    world_->endFrame(start, length);
  ++frame_;
  record.frame = frame_;
  record.time = time();
  return record;
}

}  // namespace largesteps::engine
