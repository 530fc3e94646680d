#include "largesteps/engine/body_attachments.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace largesteps::engine {

void BodyAttachments::attach(cloth::Cloth& cloth, cloth::Index particle, int body,
                             const PhysicsWorld& world) {
  const std::string label = "body attachment of particle " + std::to_string(particle);
  if (cloth_ != nullptr && cloth_ != &cloth) {
    throw std::invalid_argument(label +
                                ": these attachments belong to another cloth (use one "
                                "BodyAttachments per cloth)");
  }
  if (particle < 0 || particle >= cloth.asset().particleCount()) {
    throw std::invalid_argument(label + ": the particle must be in 0.." +
                                std::to_string(cloth.asset().particleCount() - 1));
  }
  if (body < 0 || body >= world.bodyCount()) {
    throw std::invalid_argument(label + ": body " + std::to_string(body) +
                                " is not in the world (it has " +
                                std::to_string(world.bodyCount()) + " bodies)");
  }
  const cloth::Vector3 position = cloth::particle(cloth.state().positions, particle);
  cloth::ParticleConstraint pin;
  pin.particle = particle;
  pin.kind = cloth::ConstraintKind::Pin;
  pin.anchor = position;
  // Throws std::invalid_argument when the particle already has a constraint.
  cloth.addConstraint(pin);
  cloth_ = &cloth;

  Attachment attachment;
  attachment.particle = particle;
  attachment.body = body;
  attachment.localPoint = world.poseOf(body).toLocal(position);
  attachment.constraint = cloth.constraints().size() - 1;
  attachments_.push_back(attachment);
}

cloth::Vector3 BodyAttachments::pointAt(const Attachment& attachment, const PhysicsWorld& world,
                                        double time) const {
  return world.poseAt(attachment.body, time).toWorld(attachment.localPoint);
}

cloth::ParticleConstraint& BodyAttachments::findPin(cloth::Cloth& cloth,
                                                    Attachment& attachment) const {
  std::vector<cloth::ParticleConstraint>& constraints = cloth.constraints();
  const auto isPin = [&](const cloth::ParticleConstraint& c) {
    return c.particle == attachment.particle && c.kind == cloth::ConstraintKind::Pin;
  };
  // Where it was last time: constraints are only appended, so this is the usual case.
  if (attachment.constraint < constraints.size() && isPin(constraints[attachment.constraint])) {
    return constraints[attachment.constraint];
  }
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    if (isPin(constraints[k])) {
      attachment.constraint = k;
      return constraints[k];
    }
  }
  throw std::logic_error("body attachment of particle " + std::to_string(attachment.particle) +
                         ": its pin is no longer in the cloth's constraints");
}

void BodyAttachments::update(cloth::Cloth& cloth, const PhysicsWorld& world, double time,
                             double duration) {
  if (!std::isfinite(time) || !std::isfinite(duration) || !(duration > 0.0)) {
    throw std::invalid_argument(
        "body attachments: update needs a finite time and a positive "
        "finite duration, got " +
        std::to_string(time) + " s and " + std::to_string(duration) + " s");
  }
  if (attachments_.empty())
    return;
  if (cloth_ != &cloth) {
    throw std::invalid_argument(
        "body attachments: update was given another cloth than the one "
        "the pins are in");
  }
  for (Attachment& attachment : attachments_) {
    cloth::ParticleConstraint& pin = findPin(cloth, attachment);
    const cloth::Vector3 start = pointAt(attachment, world, time);
    const cloth::Vector3 end = pointAt(attachment, world, time + duration);
    pin.anchor = start;
    pin.anchorVelocity = (end - start) / duration;
  }
}

}  // namespace largesteps::engine
