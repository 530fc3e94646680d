// Internal forces sum to zero, so a free cloth's centre of mass falls exactly as backward Euler
// predicts for gravity alone, however the cloth deforms (up to the solver's tolerance).

#include <catch2/catch.hpp>
#include <random>

#include "scene_test_support.h"

using namespace largesteps;

TEST_CASE("free-fall: the centre of mass follows backward Euler for gravity", "[invariant]") {
  samples::SceneOptions options;
  options.resolution = 12;
  options.cloth.solver.tolerance = 1e-12;
  options.cloth.stepper.adaptive = false;  // one known step per frame, to predict it exactly
  engine::Scene scene = samples::buildFreeFall(options);
  cloth::Cloth& sheet = testing::firstCloth(scene);

  // Crumple the sheet and give it a random spin so that the internal forces are large.
  std::mt19937 generator(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  cloth::ClothState& state = sheet.state();
  for (cloth::Index i = 0; i < sheet.asset().particleCount(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      state.positions[3 * i + axis] += 0.01 * noise(generator);
      state.velocities[3 * i + axis] += 0.5 * noise(generator);
    }
  }
  double mass = 0.0;
  cloth::Vector3 momentum = cloth::Vector3::Zero();
  for (cloth::Index i = 0; i < sheet.asset().particleCount(); ++i) {
    mass += sheet.masses()[i];
    momentum += sheet.masses()[i] * cloth::particle(state.velocities, i);
  }
  cloth::Vector3 centre = testing::centreOfMass(sheet);
  cloth::Vector3 velocity = momentum / mass;
  const double h = scene.loop->framePeriod();
  const cloth::Vector3 gravity = sheet.settings().gravity;
  for (int frame = 0; frame < 30; ++frame) {
    scene.loop->tick();
    velocity += h * gravity;  // v1 = v0 + h g
    centre += h * velocity;   // x1 = x0 + h v1
    const cloth::Vector3 actual = testing::centreOfMass(sheet);
    INFO("frame " << frame << " predicted " << centre.transpose() << " got " << actual.transpose());
    REQUIRE((actual - centre).norm() < 1e-9);
  }
}
