#pragma once
// The fixed-period frame loop: every tick advances simulated time by one frame period, and each
// cloth component advances exactly one frame and reports its profile. Keeping within a budget is
// each cloth's own business (frame_budget.h); the loop only records it.
//
// A hitch makes one frame longer, as when a game stalls (a load, a breakpoint, an alt-tab) and
// hands the simulation a 100-250 ms frame: setHitch(frame, seconds) gives that frame its own
// length, for the world and the cloths alike, so a profile can include one reproducibly.
//
// With a physics world, a frame is: the world moves its kinematic bodies to the frame's chord
// (beginFrame), every cloth advances against the bodies moving along it, then the cloth's
// impulses go to the dynamic bodies and the world steps (endFrame).

#include <map>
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
  // Frame `frame` (1 for the first) lasts `seconds` instead of one period. Throws
  // std::invalid_argument for a frame below 1 or a length that is not positive and finite.
  void setHitch(int frame, double seconds);

  double framePeriod() const { return framePeriod_; }
  // The length of frame `frame`: the period, or its hitch's.
  double frameLength(int frame) const;
  int frame() const { return frame_; }
  // Simulated time after the frames done: frame x period, plus what hitches added.
  double time() const;
  const std::vector<std::unique_ptr<ClothComponent>>& components() const { return components_; }

 private:
  double framePeriod_;
  int frame_ = 0;
  std::map<int, double> hitches_;  // frame -> its length, s
  PhysicsWorld* world_ = nullptr;
  std::vector<std::unique_ptr<ClothComponent>> components_;
};

}  // namespace largesteps::engine
