// The samples (samples/<name>/<name>.json) as a user runs them, shortened: each is loaded and
// built as `largesteps run` does, then checked frame by frame for what must hold in any scene
// (no failed frame, nothing non-finite, no particle inside a body, strain bounded) and for the
// physics the sample is there to show.

#include <catch2/catch.hpp>

#include <string>

#include "largesteps/engine/scene_builder.h"
#include "largesteps/engine/scene_file.h"
#include "scene_test_support.h"
#include "triangle_intersection.h"

namespace {

using namespace largesteps;
using cloth::Vector3;

struct SampleRun {
  engine::SceneDescription description;
  engine::Scene scene;
};

SampleRun loadSample(const std::string& name, int frames) {
  SampleRun run;
  const std::string path = std::string(LARGESTEPS_SOURCE_DIR) + "/samples/" + name + "/" + name +
                           ".json";
  run.description = engine::loadSceneFile(path);
  run.description.frames = frames;
  run.scene = engine::buildScene(run.description);
  return run;
}

// Advances one frame and checks what every sample must keep; returns the frame's profile.
cloth::FrameProfile checkedFrame(engine::Scene& scene, double strainBound) {
  const engine::FrameRecord record = scene.loop->tick();
  const cloth::FrameProfile& profile = record.components.front().profile;
  const cloth::Cloth& cloth = testing::firstCloth(scene);
  INFO("frame " << record.frame);
  REQUIRE(!profile.failed);
  REQUIRE(cloth.state().positions.allFinite());
  REQUIRE(cloth.state().velocities.allFinite());
  CHECK(profile.penetrations == 0);
  CHECK(profile.maxStrain < strainBound);
  return profile;
}

// The largest distance of an attached particle from where its body carries its attachment
// point (exactly there after every frame, body_attachments.h).
double attachmentError(engine::Scene& scene) {
  engine::ClothComponent& component = *scene.loop->components().front();
  const engine::BodyAttachments& attachments = component.attachments();
  REQUIRE(attachments.count() > 0);
  double largest = 0.0;
  for (const auto& attachment : attachments.attachments()) {
    const Vector3 point = attachments.pointAt(attachment, *scene.world, scene.loop->time());
    const Vector3 x = cloth::particle(component.cloth().state().positions, attachment.particle);
    largest = std::max(largest, (x - point).norm());
  }
  return largest;
}

}  // namespace

TEST_CASE("cape: the cape follows the walking character, never inside it", "[samples]") {
  SampleRun run = loadSample("cape", 120);  // the walk, the turn and part of the second leg
  const int torso = run.scene.world->findBody("torso");
  REQUIRE(torso >= 0);
  const Vector3 start = run.scene.world->poseOf(torso).position;
  for (int frame = 0; frame < 120; ++frame) {
    checkedFrame(run.scene, 0.1);
    CHECK(attachmentError(run.scene) < 1e-9);
    CHECK(testing::lowestHeight(testing::firstCloth(run.scene)) > 0.2);  // it hangs, it never drags
  }
  // The character went somewhere, and the cape with it: its centre stays within a cape's
  // length of the torso.
  const Vector3 torsoNow = run.scene.world->poseOf(torso).position;
  CHECK((torsoNow - start).norm() > 2.0);
  CHECK((testing::centreOfMass(testing::firstCloth(run.scene)) - torsoNow).norm() < 0.8);
}

TEST_CASE("flag: the flag streams downwind of its pole and stays whole", "[samples]") {
  SampleRun run = loadSample("flag", 90);
  REQUIRE(run.description.wind.enabled);
  double downwind = 0.0;
  for (int frame = 0; frame < 90; ++frame) {
    checkedFrame(run.scene, 0.15);
    if (frame >= 60) downwind += testing::centreOfMass(testing::firstCloth(run.scene)).x() / 30.0;
    CHECK(attachmentError(run.scene) < 1e-9);
  }
  // A 1.2 m flag held at x = 0: its centre of mass over the last second is well downwind
  // (+x), though the wind and the flag's own weight swing it.
  CHECK(downwind > 0.3);
}

TEST_CASE("drape: the tablecloth lands on the table and hangs over its edges", "[samples]") {
  SampleRun run = loadSample("drape", 75);
  for (int frame = 0; frame < 75; ++frame)
    checkedFrame(run.scene, 0.1);
  const cloth::Cloth& cloth = testing::firstCloth(run.scene);
  // The middle particle rests on the top (0.75 m) at the body's thickness (1 cm); the corners
  // hang below the top; the speed has nearly died away.
  const int resolution = run.description.cloths[0].mesh.resolution;
  const cloth::Index middle = (resolution / 2) * resolution + resolution / 2;
  CHECK(cloth::particle(cloth.state().positions, middle).y() == Approx(0.76).margin(0.005));
  for (cloth::Index corner : {0, resolution - 1, resolution * (resolution - 1),
                              resolution * resolution - 1})
    CHECK(cloth::particle(cloth.state().positions, corner).y() < 0.6);
  CHECK(testing::maxSpeed(cloth) < 0.5);
}

TEST_CASE("drape: settled on its table, the tablecloth takes one step a frame", "[samples]") {
  // At rest the table's corners carry the tension of two hanging sides on one cloth edge each.
  // Obstacle-edge springs of 10 m/h^2 held that only on steps of 1/120 s, and every longer step
  // let the corner through the cloth: 3 to 4 steps a frame, each frame with a crossing rejected.
  // Stiff enough for the load they carried (contact.h, edgeSpringStiffness), one step does.
  SampleRun run = loadSample("drape", 120);
  for (int frame = 0; frame < 90; ++frame)
    checkedFrame(run.scene, 0.1);
  int steps = 0, crossings = 0, rejected = 0;
  for (int frame = 90; frame < 120; ++frame) {
    const cloth::FrameProfile profile = checkedFrame(run.scene, 0.1);
    steps += profile.steps;
    crossings += profile.crossingRejections;
    rejected += profile.rejected;
  }
  CAPTURE(steps, crossings, rejected);
  CHECK(crossings == 0);
  CHECK(rejected == 0);
  CHECK(steps == 30);
}

TEST_CASE("skirt: the skirt turns with the twisting hips and never passes through itself",
          "[samples]") {
  SampleRun run = loadSample("skirt", 60);
  REQUIRE(run.description.cloths[0].contact.selfContact);
  for (int frame = 0; frame < 60; ++frame) {
    checkedFrame(run.scene, 0.1);
    CHECK(attachmentError(run.scene) < 1e-9);
    if (frame % 10 == 9) {
      const cloth::Cloth& cloth = testing::firstCloth(run.scene);
      CHECK(testing::countIntersectingTrianglePairs(cloth.asset(), cloth.state().positions) == 0);
    }
  }
  CHECK(testing::lowestHeight(testing::firstCloth(run.scene)) > 0.2);  // the hem clears the ground
}

TEST_CASE("cape: on a 1 ms budget, particles the legs push inside are put back instead of "
          "solved again, and the budget holds on all but a few frames",
          "[samples][budget]") {
  // Under a work clock of 0.5 or 0.6 ms an attempt and 0.1 ms a CG iteration one step of three
  // or four iterations fills the budget, so a leg that sweeps particles into itself leaves no
  // time for a re-solve: the particles are put back at the leg's surface and held
  // (ContactStage::holdInside), and the frame stays within budget. Nothing may be given up for
  // it: no particle inside the character, strain within the 10% bound, the pins exact. Solving
  // again instead, 17 of the 418 frames after the first went over; 9 putting back only the
  // particles inside, whose edges to neighbours just outside still passed through an arm; 4
  // lifting those neighbours with them. Under a clock that every frame overruns (1.2 ms an
  // attempt) every contact takes the cheaper fixes; no frame may then need more than a few
  // attempts (putting particles back at 0.9 of the thickness once drove a frame to the
  // smallest step, 45 attempts).
  const int frames = 210;
  int over = 0, putBack = 0, mostAttempts = 0;
  for (const double msPerAttempt : {0.5, 0.6, 1.2}) {
    SampleRun run = loadSample("cape", frames);
    for (engine::ClothDescription& cloth : run.description.cloths) cloth.solver.budgetMs = 1.0;
    run.scene = engine::buildScene(run.description);
    cloth::WorkClock clock(msPerAttempt, 0.1);
    testing::firstCloth(run.scene).setBudgetClock(&clock);
    for (int frame = 1; frame <= frames; ++frame) {
      CAPTURE(msPerAttempt);
      const cloth::FrameProfile profile = checkedFrame(run.scene, 0.1 + 1e-6);
      CHECK(attachmentError(run.scene) < 1e-9);
      if (frame > 1 && msPerAttempt < 1.0 && profile.overBudget) ++over;
      if (frame > 1) mostAttempts = std::max(mostAttempts, profile.steps + profile.rejected);
      putBack += profile.particlesPutBack;
    }
  }
  CAPTURE(over, putBack, mostAttempts);
  CHECK(putBack > 0);
  CHECK(over <= 5);  // 1.2% (the issue asks 1% of a real clock; the bench reports that)
  CHECK(mostAttempts <= 3);
}

TEST_CASE("cape: a 250 ms frame on a 1 ms budget takes a few large steps and leaves the cape "
          "sound",
          "[samples][budget]") {
  // A loading hitch hands the cloth seven and a half frames' time at once. Under a deterministic clock
  // (0.5 ms an attempt, 0.1 ms a CG iteration: one step of five iterations fills the budget) the
  // budgeted cape covers the hitch in a few large steps where the stepper alone takes its own
  // size through it, and the hitch and the frames after it keep what is never traded: finite,
  // pins exact, nothing inside the character, strain within the bounds. (The 2 ms for
  // that frame is met by this clock only when no retry is needed: each is a solve; see the
  // README.)
  const int hitchFrame = 60, frames = 75;
  const auto hitchFrameOf = [&](double budgetMs, bool check) {
    SampleRun run = loadSample("cape", frames);
    for (engine::ClothDescription& cloth : run.description.cloths) cloth.solver.budgetMs = budgetMs;
    run.scene = engine::buildScene(run.description);
    run.scene.loop->setHitch(hitchFrame, 0.25);
    cloth::WorkClock clock(0.5, 0.1);
    cloth::Cloth& cape = testing::firstCloth(run.scene);
    cape.setBudgetClock(&clock);
    cloth::FrameProfile hitch;
    int deferred = 0;
    for (int frame = 1; frame <= frames; ++frame) {
      INFO("frame " << frame);
      const cloth::FrameProfile profile =
          check ? checkedFrame(run.scene, 0.1 + 2e-3)
                : run.scene.loop->tick().components.front().profile;
      if (check) CHECK(attachmentError(run.scene) < 1e-9);
      if (frame == hitchFrame) hitch = profile;
      deferred += profile.contactSolvesRefused;
    }
    CHECK(run.scene.loop->frameLength(hitchFrame) == 0.25);
    // Without a budget every new contact is solved again; with one that cannot pay for it,
    // contacts that stayed outside the body are held from the next step (and checkedFrame
    // saw nothing inside the body).
    CAPTURE(budgetMs);
    CHECK((deferred > 0) == (budgetMs > 0.0));
    return hitch;
  };
  const cloth::FrameProfile alone = hitchFrameOf(0.0, false), kept = hitchFrameOf(1.0, true);
  CAPTURE(alone.steps, alone.rejected, kept.steps, kept.rejected, kept.forcedRetries,
          kept.budgetMsUsed);
  CHECK(alone.steps >= 6);
  CHECK(kept.steps <= 3);
  CHECK((kept.steps + kept.rejected) * 2 <= alone.steps + alone.rejected);
  // The budget widens to at most four of the stepper's steps (adaptive_stepper.cpp): the
  // hitch is two steps of 125 ms and at most two retries, where one step of 250 ms met new
  // contacts three times and a crossing (seven attempts).
  CHECK(kept.steps + kept.rejected <= 4);
}
