#include "largesteps/cloth/cloth.h"

#include <stdexcept>

#include "largesteps/cloth/parallel.h"

namespace largesteps::cloth {

Cloth::Cloth(std::shared_ptr<const ClothAsset> asset, const ClothSettings& settings)
    : asset_(std::move(asset)),
      settings_(settings),
      forces_(ForceModel::fromMaterial(settings.material)) {
  const Index n = asset_->particleCount();
  masses_.resize(n);
  externalForce_.setZero(3 * n);
  for (Index i = 0; i < n; ++i) {
    masses_[i] = settings_.material.density * asset_->lumpedAreas()[i];
    particle(externalForce_, i) = masses_[i] * settings_.gravity;
  }
  positionCorrection_.setZero(3 * n);
  state_.positions.resize(3 * n);
  for (Index i = 0; i < n; ++i)
    particle(state_.positions, i) = asset_->restPositions()[i];
  state_.velocities.setZero(3 * n);
  state_.lastVelocityChange.setZero(3 * n);
  integrator_ = makeIntegrator(settings_.integrator, *asset_);
  // The solver's hierarchy now: it was 18 ms of a 64x64 sheet's first frame (of 25).
  integrator_->prepare(settings_.solver);
}

FrameProfile Cloth::advance(double duration) {
  const StepInputs inputs{*asset_,          forces_,
                          masses_,          externalForce_,
                          constraints_,     positionCorrection_,
                          settings_.solver,
                          threadsForParticles(settings_.threads, asset_->particleCount()),
                          nullptr,
                          settings_.air.enabled ? &settings_.air : nullptr,
                          {settings_.material.maxStretch, settings_.material.maxCompression}};
  if (settings_.contact.selfContact && !contacts_.hasHierarchy()) {
    throw std::logic_error("cloth: self-contact is on but no triangle hierarchy was set");
  }
  const bool withContact = contacts_.active(settings_.contact);
  StepperContext context;
  if (withContact) {
    context.contacts = &contacts_;
    context.contactSettings = &settings_.contact;
  }
  context.budget = &budget_;
  context.budgetSettings = &settings_.budget;
  FrameProfile frame =
      stepper_.advance(*integrator_, inputs, settings_.stepper, duration, constraints_, state_,
                       context);
  if (withContact) {
    const ContactCounts counts = contacts_.counts();
    frame.contacts = counts.obstacleContacts;
    frame.selfContacts = counts.springs;
    frame.edgeContacts = counts.edgeSprings;
    frame.penetrations = contacts_.penetrations(state_.positions, state_.time);
  }
  return frame;
}

void Cloth::pin(Index particleIndex) {
  ParticleConstraint constraint;
  constraint.particle = particleIndex;
  constraint.kind = ConstraintKind::Pin;
  if (particleIndex >= 0 && particleIndex < asset_->particleCount()) {
    constraint.anchor = particle(state_.positions, particleIndex);
  }
  addConstraint(constraint);
}

void Cloth::addConstraint(const ParticleConstraint& constraint) {
  std::vector<ParticleConstraint> next = constraints_;
  next.push_back(constraint);
  if (std::string problem = validateConstraints(next, asset_->particleCount()); !problem.empty()) {
    throw std::invalid_argument("cloth constraints: " + problem);
  }
  constraints_ = std::move(next);
}

double Cloth::maxStrain() const {
  StretchMeasure measure;
  measure.measure(*asset_, state_.positions);
  return measure.maxStrain;
}

}  // namespace largesteps::cloth
