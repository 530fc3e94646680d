// Snapshots of a cloth (cloth_snapshot.h): the checks, and the snapshot and restore of Cloth and
// of its contact stage. Both classes' parts live here so that the list of what survives a frame
// is in one place; a member added to either that lives across steps belongs here too.

#include "largesteps/cloth/cloth_snapshot.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "largesteps/cloth/cloth.h"
#include "largesteps/cloth/contact_stage.h"

namespace largesteps::cloth {
namespace {

std::string sizeProblem(const char* what, Eigen::Index size, Eigen::Index expected) {
  return std::string(what) + ": " + std::to_string(size) + " entries, expected " +
         std::to_string(expected);
}

template <class List>
bool sizeIsNoneOr(const List& list, Eigen::Index expected) {
  const auto size = static_cast<Eigen::Index>(list.size());
  return size == 0 || size == expected;
}

// Empty when every index is a particle and none repeats.
std::string indexProblem(const char* what, const std::vector<Index>& list, Index particleCount) {
  std::vector<char> seen(static_cast<std::size_t>(particleCount), 0);
  for (const Index p : list) {
    if (p < 0 || p >= particleCount)
      return std::string(what) + " names particle " + std::to_string(p) + " of " +
             std::to_string(particleCount);
    if (seen[static_cast<std::size_t>(p)]++)
      return std::string(what) + " names particle " + std::to_string(p) + " twice";
  }
  return {};
}

std::string contactProblem(const ContactMemory& memory, Index particleCount) {
  const Eigen::Index n = particleCount;
  const bool used = !memory.released.empty();
  const Eigen::Index perParticle = used ? n : 0;
  const std::pair<const char*, Eigen::Index> sizes[] = {
      {"the contact memory's released flags", static_cast<Eigen::Index>(memory.released.size())},
      {"the contact memory's contact flags", static_cast<Eigen::Index>(memory.wasContact.size())},
      {"the contact memory's sliding flags", static_cast<Eigen::Index>(memory.sliding.size())},
      {"the contact memory's normal forces",
       static_cast<Eigen::Index>(memory.lastNormalForce.size())},
      {"the contact memory's edge loads", static_cast<Eigen::Index>(memory.edgeLoad.size())},
  };
  for (const auto& [what, size] : sizes) {
    if (size != perParticle)
      return sizeProblem(what, size, perParticle);
  }
  if (memory.frictionDirection.size() != 3 * perParticle)
    return sizeProblem("the contact memory's friction directions", memory.frictionDirection.size(),
                       3 * perParticle);
  if (!sizeIsNoneOr(memory.sideReference, 3 * n))
    return sizeProblem("the contact memory's side reference", memory.sideReference.size(), 3 * n);
  if (!used && (!memory.releasedList.empty() || !memory.lastContacts.empty()))
    return "the contact memory lists particles but has no per-particle flags";
  if (std::string problem = indexProblem("the released list", memory.releasedList, particleCount);
      !problem.empty())
    return problem;
  return indexProblem("the last contacts", memory.lastContacts, particleCount);
}

}  // namespace

std::string checkSnapshot(const ClothSnapshot& snapshot, Index particleCount,
                          const std::vector<ParticleConstraint>& constraints) {
  const ClothState& state = snapshot.state;
  const Eigen::Index size = 3 * static_cast<Eigen::Index>(particleCount);
  if (state.positions.size() != size)
    return sizeProblem("the positions", state.positions.size(), size);
  if (state.velocities.size() != size)
    return sizeProblem("the velocities", state.velocities.size(), size);
  if (state.lastVelocityChange.size() != size)
    return sizeProblem("the last velocity change", state.lastVelocityChange.size(), size);
  // The stepper never writes a state that is not finite, so such a snapshot was not taken from
  // a cloth.
  if (!state.positions.allFinite() || !state.velocities.allFinite() ||
      !state.lastVelocityChange.allFinite())
    return "the state is not finite";
  if (!std::isfinite(state.time) || !std::isfinite(state.nextStepSize) ||
      state.nextStepSize < 0.0 || state.goodStepsInARow < 0)
    return "the time, step size or count of good steps is not a valid value";

  if (snapshot.constraints.size() != constraints.size())
    return "it has " + std::to_string(snapshot.constraints.size()) + " constraints, the cloth " +
           std::to_string(constraints.size());
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    const ParticleConstraint& saved = snapshot.constraints[k];
    if (saved.particle != constraints[k].particle || saved.kind != constraints[k].kind)
      return "constraint " + std::to_string(k) + " is on particle " +
             std::to_string(saved.particle) + ", the cloth's on particle " +
             std::to_string(constraints[k].particle) + " (or of another kind)";
    if (!saved.anchor.allFinite() || !saved.anchorVelocity.allFinite())
      return "constraint " + std::to_string(k) + " has a non-finite anchor";
  }
  if (std::string problem = validateConstraints(snapshot.constraints, particleCount);
      !problem.empty())
    return problem;
  return contactProblem(snapshot.contact, particleCount);
}

ContactMemory ContactStage::memory() const {
  ContactMemory memory;
  memory.released = released_;
  memory.wasContact = wasContact_;
  memory.sliding = sliding_;
  memory.lastNormalForce = lastNormalForce_;
  memory.edgeLoad = edgeLoad_;
  memory.frictionDirection = frictionDirection_;
  memory.sideReference = sideReference_;
  memory.releasedList = releasedList_;
  memory.lastContacts = lastContacts_;
  return memory;
}

void ContactStage::restoreMemory(const ContactMemory& memory) {
  if (memory.released.empty()) {
    // As new: with no per-particle lists, the next detect() sizes and zeroes all of them, and
    // takes its side reference from the positions it is given.
    inContact_.clear();
    releasedList_.clear();
    lastContacts_.clear();
    sideReference_.resize(0);
    return;
  }
  resize(static_cast<Index>(memory.released.size()));
  // nearObstacle_ is all zero between calls of detect(), and userConstrained_, inContact_ and
  // the per-attempt lists are rebuilt before they are read: none of them is memory.
  released_ = memory.released;
  wasContact_ = memory.wasContact;
  sliding_ = memory.sliding;
  lastNormalForce_ = memory.lastNormalForce;
  edgeLoad_ = memory.edgeLoad;
  frictionDirection_ = memory.frictionDirection;
  sideReference_ = memory.sideReference;
  releasedList_ = memory.releasedList;
  lastContacts_ = memory.lastContacts;
}

ClothSnapshot Cloth::snapshot() const {
  return ClothSnapshot{state_, constraints_, contacts_.memory()};
}

void Cloth::restore(const ClothSnapshot& snapshot) {
  if (std::string problem = checkSnapshot(snapshot, asset_->particleCount(), constraints_);
      !problem.empty()) {
    throw std::invalid_argument("cloth snapshot: " + problem);
  }
  state_ = snapshot.state;
  constraints_ = snapshot.constraints;
  contacts_.restoreMemory(snapshot.contact);
}

}  // namespace largesteps::cloth
