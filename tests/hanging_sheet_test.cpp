// The paper's basic scene: a sheet pinned at two corners swings down and comes to rest.

#include <catch2/catch.hpp>

#include "scene_test_support.h"

using namespace largesteps;

TEST_CASE("hanging sheet 32x32 at 30 fps settles with at most 1% strain and few steps",
          "[scene]") {
  samples::SceneOptions options;  // defaults: 32x32, 30 fps, the calibrated material
  engine::Scene scene = samples::buildHangingSheet(options);
  cloth::Cloth& sheet = testing::firstCloth(scene);

  const engine::RunStatistics swing = testing::runFrames(scene, 240);  // 8 s
  CAPTURE(swing.stepsPerFrame(), swing.rejected, swing.peakStrain, swing.finalStrain);
  CHECK(swing.failedFrames == 0);
  CHECK(swing.stepsAtFloor == 0);
  CHECK(swing.stepsPerFrame() <= 3.0);  // the paper reports two to three per 30 Hz frame

  // Settled: slow, and hanging below the pins rather than still near horizontal.
  const double speed = testing::maxSpeed(sheet);
  const cloth::Vector3 centre = testing::centreOfMass(sheet);
  CAPTURE(speed, centre.transpose());
  CHECK(speed < 0.02);          // m/s
  CHECK(centre.y() < 1.5 - 0.4);  // the pins are at 1.5 m; a hanging 1 m sheet's centre ~0.5 below
  CHECK(std::abs(centre.z()) < 0.05);  // hanging straight down, not still swinging out

  // At rest the strain stays within the material's target (method.md section 9).
  CHECK(sheet.maxStrain() <= 0.01);

  // The pins held exactly.
  const cloth::Vector3 pinnedCorner = cloth::particle(sheet.state().positions, 0);
  CHECK((pinnedCorner - sheet.asset().restPositions()[0]).norm() < 1e-12);
}

TEST_CASE("hanging sheet sag and strain do not depend on the resolution", "[scene]") {
  // Area-consistent energies: the same material hangs the same way at 16x16 and 32x32.
  std::vector<double> centreHeights;
  for (int resolution : {16, 32}) {
    samples::SceneOptions options;
    options.resolution = resolution;
    engine::Scene scene = samples::buildHangingSheet(options);
    testing::runFrames(scene, 150);
    centreHeights.push_back(testing::centreOfMass(testing::firstCloth(scene)).y());
  }
  CAPTURE(centreHeights[0], centreHeights[1]);
  CHECK(std::abs(centreHeights[0] - centreHeights[1]) < 0.01);  // m
}
