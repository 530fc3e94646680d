#pragma once
// Helpers for tests that run the built-in scenes through the same builders the program uses.

#include "largesteps/engine/run_statistics.h"
#include "scenes/built_in_scenes.h"

namespace largesteps::testing {

inline cloth::Cloth& firstCloth(engine::Scene& scene) {
  return scene.loop->components().front()->cloth();
}

// Runs `frames` frames and returns the run's figures.
inline engine::RunStatistics runFrames(engine::Scene& scene, int frames) {
  engine::RunRecorder recorder;
  for (int frame = 0; frame < frames; ++frame) {
    const engine::FrameRecord record = scene.loop->tick();
    recorder.record(record.components.front().profile, record.components.front().overBudget);
  }
  return recorder.statistics();
}

inline double maxSpeed(const cloth::Cloth& cloth) {
  double speed = 0.0;
  for (cloth::Index i = 0; i < cloth.asset().particleCount(); ++i) {
    speed = std::max(speed, cloth::particle(cloth.state().velocities, i).norm());
  }
  return speed;
}

// The lowest and the highest particle's height (y), m.
inline double lowestHeight(const cloth::Cloth& cloth) {
  double lowest = 1e9;
  for (cloth::Index p = 0; p < cloth.asset().particleCount(); ++p)
    lowest = std::min(lowest, cloth::particle(cloth.state().positions, p).y());
  return lowest;
}

inline double highestHeight(const cloth::Cloth& cloth) {
  double highest = -1e9;
  for (cloth::Index p = 0; p < cloth.asset().particleCount(); ++p)
    highest = std::max(highest, cloth::particle(cloth.state().positions, p).y());
  return highest;
}

inline cloth::Vector3 centreOfMass(const cloth::Cloth& cloth) {
  cloth::Vector3 sum = cloth::Vector3::Zero();
  double mass = 0.0;
  for (cloth::Index i = 0; i < cloth.asset().particleCount(); ++i) {
    sum += cloth.masses()[i] * cloth::particle(cloth.state().positions, i);
    mass += cloth.masses()[i];
  }
  return sum / mass;
}

}  // namespace largesteps::testing
