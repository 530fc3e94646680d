#pragma once
// One simulated cloth: a shared asset, its settings, its state and its constraints, advanced a
// frame at a time. This is what a game holds; it needs nothing from largesteps' engine.
//
//   auto asset = ClothAsset::fromMesh(makeGridSheet(32, 1.0, 1.0, origin, vAxis));
//   Cloth cloth(asset, ClothSettings{});
//   cloth.pin(0);
//   every frame: FrameProfile profile = cloth.advance(1.0 / 60.0);
//
// Contact plugs in from outside (collider.h): setObstacles with any ObstacleCollider (for
// example largesteps::bullet::BulletObstacles over the game's own Bullet world), and for
// cloth-cloth contact settings.contact.selfContact with a TriangleHierarchy (for example
// largesteps::fcl_backend::FclTriangleHierarchy).

#include <memory>
#include <vector>

#include "largesteps/cloth/adaptive_stepper.h"
#include "largesteps/cloth/aerodynamics.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/cloth_snapshot.h"
#include "largesteps/cloth/cloth_state.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/frame_budget.h"
#include "largesteps/cloth/integrator.h"
#include "largesteps/cloth/material.h"
#include "largesteps/cloth/solver_settings.h"

namespace largesteps::cloth {

struct ClothSettings {
  ClothMaterial material;
  IntegratorKind integrator = IntegratorKind::ImplicitEuler;
  PcgSettings solver;
  StepperSettings stepper;
  Vector3 gravity = Vector3(0.0, -9.81, 0.0);  // m/s^2; +y is up
  // Threads a step may use; 0 takes every core. A game caps it to leave cores to itself.
  // A small cloth uses fewer (one per 8192 particles, threadsForParticles in parallel.h).
  // Results are the same for any count.
  int threads = 0;
  ContactSettings contact;
  // Drag and lift against a gusty wind; off by default (air.enabled).
  AirSettings air;
  // The per-frame CPU budget (frame_budget.h); budget.budgetMs 0 (the default) is no budget.
  BudgetSettings budget;
};

class Cloth {
 public:
  Cloth(std::shared_ptr<const ClothAsset> asset, const ClothSettings& settings);

  // Advances simulated time by `duration` seconds (one frame).
  FrameProfile advance(double duration);

  // Pins a particle where it is now; addConstraint takes any pin, line or plane, moving or not.
  void pin(Index particle);
  void addConstraint(const ParticleConstraint& constraint);
  std::vector<ParticleConstraint>& constraints() { return constraints_; }
  const std::vector<ParticleConstraint>& constraints() const { return constraints_; }

  // Obstacles the cloth collides with, borrowed (null: none). The owner of the obstacles
  // moves them frame by frame (ObstacleCollider's frame protocol) around advance().
  void setObstacles(ObstacleCollider* obstacles) {
    contacts_.setObstacles(obstacles);
    if (obstacles != nullptr)
      obstacles->prepare(*asset_, state_.positions);
  }
  // The hierarchy cloth-cloth contact uses; contact.selfContact switches it on and off.
  void setTriangleHierarchy(std::unique_ptr<TriangleHierarchy> hierarchy) {
    contacts_.setHierarchy(std::move(hierarchy), *asset_, state_.positions,
                           settings_.contact.thickness);
  }
  bool hasTriangleHierarchy() const { return contacts_.hasHierarchy(); }
  ContactSettings& contactSettings() { return settings_.contact; }
  // The budget of every following frame (ms of CPU per frame; 0: none).
  void setBudgetMs(double budgetMs) { settings_.budget.budgetMs = budgetMs; }
  // The clock the budget reads (borrowed; null: the CPU time of the calling thread). A
  // WorkClock makes a budgeted run reproducible bit for bit.
  void setBudgetClock(BudgetClock* clock) { budget_.setClock(clock); }
  const FrameBudget& budget() const { return budget_; }

  const ClothAsset& asset() const { return *asset_; }
  const ClothSettings& settings() const { return settings_; }
  const std::vector<double>& masses() const { return masses_; }
  ClothState& state() { return state_; }
  const ClothState& state() const { return state_; }
  Integrator& integrator() { return *integrator_; }
  const Integrator& integrator() const { return *integrator_; }
  // Largest | |w| - 1 | of the current state.
  double maxStrain() const;

  // Between frames: everything the cloth's future depends on (cloth_snapshot.h), and putting it
  // back into a cloth built the same way, which then continues bit for bit. restore throws
  // std::invalid_argument saying what does not fit (checkSnapshot), and then changes nothing.
  ClothSnapshot snapshot() const;
  void restore(const ClothSnapshot& snapshot);

 private:
  std::shared_ptr<const ClothAsset> asset_;
  ClothSettings settings_;
  ForceModel forces_;
  std::vector<double> masses_;
  Vector externalForce_, positionCorrection_;
  std::vector<ParticleConstraint> constraints_;
  ClothState state_;
  std::unique_ptr<Integrator> integrator_;
  AdaptiveStepper stepper_;
  ContactStage contacts_;
  FrameBudget budget_;
};

}  // namespace largesteps::cloth
