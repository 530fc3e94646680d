#pragma once
// Cloth particles pinned to rigid bodies: a cape's shoulder line on a character, a flag's edge
// on its pole. Each attached particle gets a pin constraint whose anchor rides with a point
// fixed in the body's frame; once a frame the anchor is set to that point at the frame start,
// moving at constant velocity so that it reaches the point at the frame end exactly.
//
// One BodyAttachments per cloth. The pins are one-way: the body carries the cloth, the cloth's
// pull does not act on the body. On a dynamic body the point's frame-end position is the one
// predicted from its frame-start velocities (PhysicsWorld::poseAt), which Bullet's step may
// then change; the next frame starts from where the body really is.

#include <cstddef>
#include <vector>

#include "largesteps/cloth/cloth.h"
#include "largesteps/engine/physics_world.h"

namespace largesteps::engine {

class BodyAttachments {
 public:
  struct Attachment {
    cloth::Index particle = 0;
    int body = -1;
    cloth::Vector3 localPoint = cloth::Vector3::Zero();  // in the body's frame, m
    std::size_t constraint = 0;  // where its pin was last found in cloth.constraints()
  };

  // Pins `particle` where it is now and fixes that point in the frame of `body` at the body's
  // current pose (PhysicsWorld::poseOf). Throws std::invalid_argument for a particle or body
  // out of range, a particle already constrained, or a second cloth.
  void attach(cloth::Cloth& cloth, cloth::Index particle, int body, const PhysicsWorld& world);

  // Call after world.beginFrame(time, duration) and before cloth.advance(duration): each pin's
  // anchor becomes the body's point at `time`, its anchorVelocity (point at time + duration -
  // point at time) / duration. Throws std::logic_error when a pin is no longer in the cloth.
  void update(cloth::Cloth& cloth, const PhysicsWorld& world, double time, double duration);

  // The attached point of `attachment` in world coordinates at `time` in the current frame.
  cloth::Vector3 pointAt(const Attachment& attachment, const PhysicsWorld& world,
                         double time) const;

  const std::vector<Attachment>& attachments() const { return attachments_; }
  int count() const { return static_cast<int>(attachments_.size()); }

 private:
  cloth::ParticleConstraint& findPin(cloth::Cloth& cloth, Attachment& attachment) const;

  const cloth::Cloth* cloth_ = nullptr;  // the cloth the pins are in, to refuse another
  std::vector<Attachment> attachments_;
};

}  // namespace largesteps::engine
