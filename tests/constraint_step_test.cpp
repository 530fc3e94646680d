// Constraints through full steps: the implicit integrator, the filtered PCG and the adaptive
// stepper together (../shared/docs/method.md section 4). A moving pin stays exactly on its
// anchor, which advances only with accepted steps, also through frames with rejected steps; a
// plane and a line constraint hold their constrained coordinates while the rest of the cloth
// moves.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "scene_test_support.h"

using namespace largesteps;

TEST_CASE("moving pins follow their anchors through rejected and accepted steps",
          "[constraints][adaptive]") {
  samples::SceneOptions options;
  options.resolution = 16;
  engine::Scene scene = samples::buildHangingSheet(options);
  cloth::Cloth& sheet = testing::firstCloth(scene);
  const cloth::Vector3 velocity(0.5, 0.2, -0.3);  // m/s
  REQUIRE(sheet.constraints().size() == 2);
  std::vector<cloth::Index> pinned;
  std::vector<cloth::Vector3> initialAnchors;
  for (cloth::ParticleConstraint& constraint : sheet.constraints()) {
    REQUIRE(constraint.kind == cloth::ConstraintKind::Pin);
    constraint.anchorVelocity = velocity;
    pinned.push_back(constraint.particle);
    initialAnchors.push_back(constraint.anchor);
  }
  // Released stretched 1.6 times along v (z), away from the pinned v = 0 edge on z = 0, so the
  // first frame snaps back and is covered in smaller steps after rejections.
  cloth::Vector& x = sheet.state().positions;
  for (cloth::Index i = 0; i < sheet.asset().particleCount(); ++i) x[3 * i + 2] *= 1.6;
  for (std::size_t k = 0; k < pinned.size(); ++k) {
    REQUIRE((cloth::particle(x, pinned[k]) - initialAnchors[k]).norm() == 0.0);
  }

  const int frames = 30;
  const double period = scene.loop->framePeriod();
  int rejectedTotal = 0;
  for (int frame = 1; frame <= frames; ++frame) {
    const cloth::FrameProfile profile = scene.loop->tick().components.front().profile;
    rejectedTotal += profile.rejected;
    const double time = frame * period;
    if (frame == 1) {
      CAPTURE(profile.steps, profile.rejected, profile.smallestStep);
      CHECK(profile.rejected > 0);
      CHECK(profile.steps > 1);
    }
    double worst = 0.0;
    for (std::size_t k = 0; k < pinned.size(); ++k) {
      const cloth::Vector3 expected = initialAnchors[k] + time * velocity;
      const cloth::Vector3 position = cloth::particle(sheet.state().positions, pinned[k]);
      worst = std::max(worst, (position - expected).norm());
    }
    CAPTURE(frame, profile.steps, profile.rejected, worst, sheet.state().time, time);
    CHECK_FALSE(profile.failed);
    CHECK(worst < 1e-9);
    CHECK(std::abs(sheet.state().time - time) < 1e-12);
  }
  CAPTURE(rejectedTotal);
  CHECK(sheet.state().time == Approx(frames * period).epsilon(1e-12));
  CHECK(scene.loop->time() == Approx(frames * period).epsilon(1e-12));
  CHECK(sheet.state().positions.allFinite());
}

TEST_CASE("plane and line constraints hold their coordinates through full steps",
          "[constraints]") {
  samples::SceneOptions options;
  options.resolution = 12;
  engine::Scene scene = samples::buildFreeFall(options);
  cloth::Cloth& sheet = testing::firstCloth(scene);
  REQUIRE(sheet.constraints().empty());
  const cloth::Index n = sheet.asset().particleCount();
  const cloth::Index planeParticle = 0;                          // (u, v) = (0, 0)
  const cloth::Index lineParticle = options.resolution - 1;      // (u, v) = (1, 0)
  const cloth::Index farParticle = n - 1;                        // (u, v) = (1, 1), free
  const cloth::Vector initial = sheet.state().positions;

  cloth::ParticleConstraint plane;
  plane.particle = planeParticle;
  plane.kind = cloth::ConstraintKind::Plane;
  plane.axis = cloth::Vector3::UnitY();  // normal: the particle slides in its horizontal plane
  plane.anchor = cloth::particle(initial, planeParticle);
  sheet.addConstraint(plane);
  cloth::ParticleConstraint line;
  line.particle = lineParticle;
  line.kind = cloth::ConstraintKind::Line;
  line.axis = cloth::Vector3::UnitX();  // direction: the particle slides along x only
  line.anchor = cloth::particle(initial, lineParticle);
  sheet.addConstraint(line);

  const engine::RunStatistics run = testing::runFrames(scene, 30);
  const cloth::Vector& x = sheet.state().positions;
  const cloth::Vector3 planeMoved = cloth::particle(x, planeParticle) -
                                    cloth::particle(initial, planeParticle);
  const cloth::Vector3 lineMoved = cloth::particle(x, lineParticle) -
                                   cloth::particle(initial, lineParticle);
  const double farDrop = initial[3 * farParticle + 1] - x[3 * farParticle + 1];
  const double centreDrop = 1.5 - testing::centreOfMass(sheet).y();
  CAPTURE(planeMoved.transpose(), lineMoved.transpose(), farDrop, centreDrop, run.rejected);
  REQUIRE(x.allFinite());
  CHECK(std::abs(planeMoved.y()) < 1e-9);
  CHECK(std::abs(lineMoved.y()) < 1e-9);
  CHECK(std::abs(lineMoved.z()) < 1e-9);
  // They did slide in their free directions (measured: the plane corner by about 0.18 m in x and
  // 0.31 m in z, the line corner by about -0.30 m in x), so neither acted as a pin.
  CHECK(std::hypot(planeMoved.x(), planeMoved.z()) > 0.05);
  CHECK(std::abs(lineMoved.x()) > 0.05);
  // The rest of the sheet fell (held by the two corners, it hangs below them).
  CHECK(farDrop > 0.3);
  CHECK(centreDrop > 0.1);
}
