#pragma once
// The contact terms of one implicit step (the paper's section 6 and equations 15-18): springs
// and friction enter A and b like any other force, linearised about the step start, so they
// are as stable at a one-frame step as the cloth's own forces.
//
// A spring of contact.h with gradient g (g_k = w_k n) has the force
//   f = -(k (gap - rest) + c (g . v - v_n)) g,   k = stiffness m / h^2,  c = damping m / h
// with m the pair's effective mass 1 / sum_k (w_k^2 / m_k). Friction at an obstacle contact is
// a force in the tangent plane, f = force - C (v - v_obstacle) (FrictionTerm).

#include <vector>

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/contact.h"

namespace largesteps::cloth {

// Friction of a sliding contact, linear in the particle's velocity v relative to the obstacle:
//   f = force - damping (v - v_obstacle)
// with force the Coulomb force -mu |f_n| d along the slip direction d, and damping
// mu |f_n| / |s| (P - d d^T) across it (the derivative of the Coulomb force, which steers the
// slip without slowing it). A sticking contact has no friction term: it is held by a full
// constraint instead (contact_stage.h).
struct FrictionTerm {
  Vector3 force = Vector3::Zero();      // N
  Matrix3 damping = Matrix3::Zero();    // N s/m, symmetric positive semidefinite, tangential
};

// What the integrator adds to A and b on top of the cloth's forces, and where it writes the
// constraint impulses the contact stage reads back. Borrowed for one step.
struct ContactTerms {
  const ContactSettings* settings = nullptr;
  const std::vector<ContactSpring>* springs = nullptr;     // cloth-cloth and obstacle edges
  const std::vector<ObstacleContact>* contacts = nullptr;  // the friction contacts
  const std::vector<FrictionTerm>* friction = nullptr;     // one per contact
  // Written after the solve when not null: A dv - b (3n), the impulse (N s) the constraints
  // applied to each particle over the step (zero, up to the solve's tolerance, where free).
  Vector* constraintImpulse = nullptr;
  // Written by an integrator with a linear system: its A of the last solve (null otherwise),
  // valid until its next step; the contact stage reads the cloth's response to the bodies it
  // pushes from it (body_response.h).
  const BlockSparseMatrix* system = nullptr;
};

// Effective mass of a spring's particles along its normal, kg.
double effectiveMass(const ContactSpring& spring, const std::vector<double>& masses);

// A spring's h c + h^2 k (kg, N s per m/s): how much its impulse over a step of `stepSize`
// grows per m/s that its two sides approach along its normal (the spring's share of A).
double springResponse(const ContactSpring& spring, const ContactSettings& settings,
                      double stepSize, const std::vector<double>& masses);

// Adds every spring's implicit terms for a step h from velocities v0 with position correction
// y: A += (h c + h^2 k) g g^T and b += h s g with
//   s = -k (gap - rest + g . (h v0 + y) - h v_n) - c (g . v0 - v_n).
void addContactSprings(const std::vector<ContactSpring>& springs, const ContactSettings& settings,
                       double stepSize, const std::vector<double>& masses, const Vector& velocities,
                       const Vector& correction, BlockSparseMatrix& matrix, Vector& rightHandSide);

// The friction of a sliding contact with normal force `normalForce` (N) and tangential slip
// velocity `slip` (m/s); `direction` is the slip direction to use when the slip is zero.
FrictionTerm slidingFriction(const ObstacleContact& contact, double normalForce,
                             const Vector3& slip, const Vector3& direction);

// Adds friction: A_pp += h damping and b_p += h (force - damping (v0_p - v_obstacle)).
void addFriction(const std::vector<ObstacleContact>& contacts,
                 const std::vector<FrictionTerm>& friction, double stepSize,
                 const Vector& velocities, BlockSparseMatrix& matrix, Vector& rightHandSide);

// The spring's scalar force (N, along g) at the end of a step from `start` to `end` positions
// and velocities `endVelocities`: what it pushed with, for the impulse back to an obstacle.
double springForceAtEnd(const ContactSpring& spring, const ContactSettings& settings,
                        double stepSize, const std::vector<double>& masses, const Vector& start,
                        const Vector& end, const Vector& endVelocities);

}  // namespace largesteps::cloth
