#pragma once
// Particle constraints by mass modification (the paper's section 5): each constrained particle
// has a filter S_i that removes its constrained directions from the solve, and a prescribed
// velocity change z_i along them. Three kinds, by how many directions they hold:
//   pin   (0 free): S = 0,              the particle follows its anchor exactly;
//   line  (1 free): S = d d^T,          it slides along the line through the anchor along d;
//   plane (2 free): S = I - n n^T,      it slides in the plane through the anchor with normal n.
// Anchors may move at a constant velocity over a step (an animated pin); the target velocity
// puts the particle exactly on the moved anchor at the end of the step, so pins never drift.

#include <string>
#include <vector>

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

enum class ConstraintKind { Pin, Line, Plane };

struct ParticleConstraint {
  Index particle = 0;
  ConstraintKind kind = ConstraintKind::Pin;
  Vector3 axis = Vector3::UnitZ();   // line direction or plane normal (unit); unused for pins
  Vector3 anchor = Vector3::Zero();  // a point of the pin, line or plane now, m
  Vector3 anchorVelocity = Vector3::Zero();  // m/s

  // Projector onto the constrained directions, I - S.
  Matrix3 constrainedProjector() const;
};

// The filter of the whole cloth: S_i for the constrained particles (all others are I).
struct ParticleFilter {
  std::vector<Index> particles;  // constrained particles, ascending
  std::vector<Matrix3> filters;  // S_i of each

  // vector_i = S_i vector_i for every constrained particle.
  void apply(Vector& vector) const;
};

// Builds S and z for a step of size h from the current positions and velocities:
// z_i = (I - S_i) ((anchor_i + h anchorVelocity_i - x_i)/h - v_i).
void buildFilter(const std::vector<ParticleConstraint>& constraints, const Vector& positions,
                 const Vector& velocities, double stepSize, ParticleFilter& filter,
                 Vector& targetVelocityChange);

// Empty when fine, else a sentence: a particle out of range, two constraints on one particle,
// a zero or non-finite axis.
std::string validateConstraints(const std::vector<ParticleConstraint>& constraints,
                                Index particleCount);

}  // namespace largesteps::cloth
