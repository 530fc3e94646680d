#pragma once
// The fixed-period frame loop: every tick advances simulated time by one frame period, and each
// cloth component advances exactly one frame and reports its profile. Keeping within a budget is
// the component's business (a later issue); the loop only records it.
//
// With a physics world, a frame is: the world moves its kinematic bodies to the frame's chord
// (beginFrame), every cloth advances against the bodies moving along it, then the cloth's
// impulses go to the dynamic bodies and the world steps (endFrame).

#include <memory>
#include <vector>

#include "largesteps/engine/cloth_component.h"

namespace largesteps::engine {

class PhysicsWorld;

struct ComponentFrame {
  const ClothComponent* component;
  cloth::FrameProfile profile;
  bool overBudget;
};

struct FrameRecord {
  int frame = 0;        // 1 for the first frame
  double time = 0.0;    // s of simulated time at the end of the frame
  std::vector<ComponentFrame> components;
};

class FrameLoop {
 public:
  static constexpr double kDefaultFramePeriod = 1.0 / 60.0;  // s

  explicit FrameLoop(double framePeriod = kDefaultFramePeriod);

  ClothComponent& add(std::unique_ptr<ClothComponent> component);
  // The world the cloths collide with, borrowed (null: none).
  void setWorld(PhysicsWorld* world) { world_ = world; }
  PhysicsWorld* world() const { return world_; }
  FrameRecord tick();
  // Continues a run from a snapshot (scene_snapshot.h): `frame` frames are done, the next tick
  // is frame + 1. Throws std::invalid_argument for a negative frame.
  void resumeAt(int frame);

  double framePeriod() const { return framePeriod_; }
  int frame() const { return frame_; }
  double time() const { return frame_ * framePeriod_; }
  const std::vector<std::unique_ptr<ClothComponent>>& components() const { return components_; }

 private:
  double framePeriod_;
  int frame_ = 0;
  PhysicsWorld* world_ = nullptr;
  std::vector<std::unique_ptr<ClothComponent>> components_;
};

}  // namespace largesteps::engine
