#include "largesteps/cloth/body_response.h"

namespace largesteps::cloth {
namespace {

// The directions a contact holds: its normal while it slides, all three while it sticks.
Matrix3 heldDirections(const ObstacleContact& contact, bool sticking) {
  return sticking ? Matrix3::Identity() : Matrix3(contact.normal * contact.normal.transpose());
}

}  // namespace

void addBodyResponse(const BodyResponseInputs& inputs, std::vector<int>& contactOf,
                     ObstacleCollider& obstacles) {
  const std::vector<ObstacleContact>& contacts = inputs.contacts;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (contacts[k].pushesObstacle)
      contactOf[contacts[k].particle] = static_cast<int>(k);
  }
  const BlockSparsityPattern& pattern = inputs.system.pattern();
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const ObstacleContact& contact = contacts[k];
    if (!contact.pushesObstacle)
      continue;
    const Matrix3 held = heldDirections(contact, inputs.sticking[k] != 0);
    const Index p = contact.particle;
    // Row p of A over the other contacts on the same body (A's pattern holds both (p, q) and
    // (q, p), so each pair is met from both ends, as the quadratic form needs).
    for (Index slot = pattern.rowStart[p]; slot < pattern.rowStart[p + 1]; ++slot) {
      const int other = contactOf[pattern.columns[slot]];
      if (other < 0 || contacts[other].obstacle != contact.obstacle)
        continue;
      const auto otherContact = static_cast<std::size_t>(other);
      const Matrix3 block = held * Matrix3(inputs.system.block(slot)) *
                            heldDirections(contacts[otherContact], inputs.sticking[otherContact] != 0);
      obstacles.addResponse(contact.obstacle, contact.point, contacts[otherContact].point, block);
    }
  }
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    contactOf[contacts[k].particle] = -1;
    // A sliding contact's friction is a damper on its slip (contact_response.h, addFriction):
    // the body sliding faster under the cloth pulls the cloth along harder, and is held back.
    if (contacts[k].pushesObstacle && inputs.sticking[k] == 0) {
      obstacles.addResponse(contacts[k].obstacle, contacts[k].point, contacts[k].point,
                            inputs.stepSize * inputs.friction[k].damping);
    }
  }
  for (std::size_t s = 0; s < inputs.springs.size(); ++s) {
    const ContactSpring& spring = inputs.springs[s];
    if (!spring.pushesObstacle || spring.obstacle < 0)
      continue;
    const double response =
        springResponse(spring, inputs.settings, inputs.stepSize, inputs.masses);
    const Matrix3 block = response * (spring.normal * spring.normal.transpose());
    obstacles.addResponse(spring.obstacle, inputs.springPoints[s], inputs.springPoints[s], block);
  }
}

}  // namespace largesteps::cloth
