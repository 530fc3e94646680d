// The adaptive stepper: violent steps are thrown away and retried smaller, then the step size
// grows back; nothing non-finite is ever written.

#include <catch2/catch.hpp>

#include "scene_test_support.h"

using namespace largesteps;

TEST_CASE("a sheet released far from rest is rejected, subdivided and recovers", "[adaptive]") {
  samples::SceneOptions options;
  engine::Scene scene = samples::buildHangingSheet(options);
  cloth::Cloth& sheet = testing::firstCloth(scene);
  // Stretch the sheet to 1.6 times its rest length along v, away from the pinned v = 0 edge
  // (which lies on z = 0, so the pins stay where they are), then let it go.
  cloth::Vector& x = sheet.state().positions;
  for (cloth::Index i = 0; i < sheet.asset().particleCount(); ++i) x[3 * i + 2] *= 1.6;

  const cloth::FrameProfile first = scene.loop->tick().components.front().profile;
  CAPTURE(first.steps, first.rejected, first.smallestStep, first.maxStrain);
  CHECK(first.rejected > 0);                 // the one-frame step snapped back too hard
  CHECK(first.steps > 1);                    // so the frame was covered in smaller steps
  CHECK(first.smallestStep < 1.0 / 30.0 / 2);
  CHECK_FALSE(first.failed);
  CHECK(sheet.state().positions.allFinite());

  // Recovers: after the snap-back the step grows back to one frame and strain returns to normal.
  testing::runFrames(scene, 90);
  const engine::RunStatistics later = testing::runFrames(scene, 30);
  CAPTURE(later.stepsPerFrame(), later.rejected, later.finalStrain);
  CHECK(later.stepsPerFrame() < 1.5);
  CHECK(later.rejected == 0);
  CHECK(later.finalStrain < 0.02);
}

TEST_CASE("a step with a failed solve is rejected, and at the floor the frame reports it",
          "[adaptive]") {
  // A solver allowed a single iteration never converges on a swinging sheet: every step fails
  // its solve check down to the floor, where finite steps are accepted and counted.
  samples::SceneOptions options;
  options.resolution = 8;
  options.cloth.solver.maxIterations = 1;
  options.cloth.solver.tolerance = 1e-12;
  options.cloth.stepper.maxHalvings = 3;
  engine::Scene scene = samples::buildHangingSheet(options);
  const cloth::FrameProfile frame = scene.loop->tick().components.front().profile;
  CAPTURE(frame.steps, frame.rejected, frame.stepsAtFloor, frame.smallestStep);
  CHECK(frame.rejected >= 3);
  CHECK(frame.stepsAtFloor == frame.steps);
  CHECK(frame.smallestStep == Approx(1.0 / 30.0 / 8.0));
  CHECK(testing::firstCloth(scene).state().positions.allFinite());
}

TEST_CASE("a step whose strain limiting takes back a large stretch is not halved to the floor",
          "[adaptive][strain limit]") {
  // A cone in the middle of the hanging sheet stretches its triangles by about 30%, three times
  // the material's bound: strain limiting takes that back on every attempt, whatever its size.
  // The stretch change the stepper judges is the solve's, which shrinks with the step; measured
  // after the limiter it stayed near 0.2 on every halving, and the frame went to the floor.
  samples::SceneOptions options;
  options.resolution = 24;
  engine::Scene scene = samples::buildHangingSheet(options);
  cloth::Cloth& sheet = testing::firstCloth(scene);
  cloth::Vector& x = sheet.state().positions;
  const cloth::Vector3 middle = 0.5 * (cloth::particle(x, 0) +
                                       cloth::particle(x, sheet.asset().particleCount() - 1));
  for (cloth::Index i = 0; i < sheet.asset().particleCount(); ++i) {
    auto p = cloth::particle(x, i);
    const double distance = (cloth::Vector3(p) - middle).norm();
    if (distance < 0.25) p.y() += 0.2 * (1.0 - distance / 0.25);
  }

  const cloth::FrameProfile first = scene.loop->tick().components.front().profile;
  CAPTURE(first.steps, first.rejected, first.stepsAtFloor, first.smallestStep,
          first.strainBeforeLimitMax, first.maxStrain);
  CHECK(first.strainLimitedSteps > 0);
  CHECK(first.strainBeforeLimitMax > 0.2);
  CHECK_FALSE(first.failed);
  CHECK(first.stepsAtFloor == 0);
  CHECK(first.steps <= 8);
  CHECK(first.maxStrain <= 0.10 + 2e-3);
}
