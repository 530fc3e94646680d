#pragma once
// The mutable state of one cloth instance: what a snapshot must hold to continue a run exactly.

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

struct ClothState {
  Vector positions;           // (3n) m
  Vector velocities;          // (3n) m/s
  Vector lastVelocityChange;  // (3n) m/s, the previous solve's dv: the next solve's warm start
  double time = 0.0;          // s of simulated time
  double nextStepSize = 0.0;  // s; the adaptive stepper's current step size (0: one frame)
  int goodStepsInARow = 0;    // accepted steps since the last rejection or growth
};

}  // namespace largesteps::cloth
