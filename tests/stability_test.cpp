// Where explicit integration fails and the paper's implicit step holds: stiff cloth, one step
// per frame.

#include <catch2/catch.hpp>

#include "scene_test_support.h"

using namespace largesteps;

namespace {

engine::Scene stiffSheet(cloth::IntegratorKind integrator, double tolerance = 1e-2) {
  samples::SceneOptions options;
  options.cloth.solver.tolerance = tolerance;
  options.resolution = 16;
  options.stiffnessScale = 1000.0;            // stretch stiffness 5e6 N/m
  options.cloth.integrator = integrator;
  options.cloth.stepper.adaptive = false;      // exactly one step per 1/30 s frame, no retries
  return samples::buildHangingSheet(options);
}

}  // namespace

TEST_CASE("implicit Euler stays finite and bounded at one step per frame with 1000x stretch",
          "[stability]") {
  // Both the classic 1e-2 tolerance and a tight 1e-4 keep it finite, bounded and within a few
  // percent of strain (measured 0.021 and 0.020 at 16x16). Before the bending scale became the
  // modulus (three times softer) the 1e-2 solve crumpled this sheet to a strain of 2.9; the
  // stepper's strainLimit now refuses such a state outright.
  const double tolerance = GENERATE(1e-2, 1e-4);
  engine::Scene scene = stiffSheet(cloth::IntegratorKind::ImplicitEuler, tolerance);
  cloth::Cloth& sheet = testing::firstCloth(scene);
  const engine::RunStatistics run = testing::runFrames(scene, 90);
  CAPTURE(tolerance, run.peakStrain, run.finalStrain, run.cgIterationsPerStep());
  CHECK(run.failedFrames == 0);
  CHECK(run.steps == 90);
  CHECK(sheet.state().positions.allFinite());
  CHECK(run.peakStrain < 0.05);
  // Bounded: nothing flies away from the pinned edge at (0, 1.5, 0); the sheet is 1 m long.
  const cloth::Vector3 pinnedEdge(0.0, 1.5, 0.0);
  double farthest = 0.0;
  for (cloth::Index i = 0; i < sheet.asset().particleCount(); ++i) {
    farthest = std::max(farthest, (cloth::particle(sheet.state().positions, i) - pinnedEdge).norm());
  }
  CHECK(farthest < 1.5);
}

TEST_CASE("symplectic Euler diverges at the same step on the same stiff sheet", "[stability]") {
  engine::Scene scene = stiffSheet(cloth::IntegratorKind::SymplecticEuler);
  cloth::Cloth& sheet = testing::firstCloth(scene);
  const engine::RunStatistics run = testing::runFrames(scene, 30);
  CAPTURE(run.failedFrames, run.peakStrain);
  // Diverged: a step became non-finite or stretched beyond the stepper's strainLimit, was refused
  // (the frame failed) and never written.
  CHECK(run.failedFrames > 0);
  CHECK(run.peakStrain <= sheet.settings().stepper.strainLimit);
  CHECK(sheet.state().positions.allFinite());
}

TEST_CASE("symplectic Euler is stable on the calibrated sheet when its steps are small enough",
          "[stability]") {
  // The same forces are fine explicitly at a tiny step: the explicit path is a fair comparison.
  samples::SceneOptions options;
  options.resolution = 8;
  options.cloth.integrator = cloth::IntegratorKind::SymplecticEuler;
  options.cloth.stepper.adaptive = false;
  options.cloth.stepper.maxStepSize = 2e-6;  // s; well below one frame, stable on this coarse mesh
  options.framesPerSecond = 3000.0;
  engine::Scene scene = samples::buildHangingSheet(options);
  const engine::RunStatistics run = testing::runFrames(scene, 30);  // 10 ms of swing
  CAPTURE(run.peakStrain);
  CHECK(run.failedFrames == 0);
  CHECK(run.peakStrain < 0.05);
}

TEST_CASE("the 1000x stiff sheet under the default adaptive stepper stays stable", "[stability]") {
  // Regression: with a warm-started solve at the classic tolerance this sheet blew up once the
  // stepper subdivided (strain above 100 within 16 frames). With the default cold start it holds.
  samples::SceneOptions options;
  options.stiffnessScale = 1000.0;
  engine::Scene scene = samples::buildHangingSheet(options);
  const engine::RunStatistics run = testing::runFrames(scene, 60);
  CAPTURE(run.stepsPerFrame(), run.rejected, run.stepsAtFloor, run.peakStrain);
  CHECK(run.failedFrames == 0);
  CHECK(run.stepsAtFloor == 0);
  CHECK(run.stepsPerFrame() <= 3.0);
  CHECK(run.peakStrain < 0.1);
}
