#pragma once
// What a step knows about contact (the paper's section 6): the particles held by obstacles, and
// the stiff, strongly damped springs between close elements. Collision back ends produce them
// (collider.h); the integrator turns contacts into constraints and springs into entries of A
// and b (contact_response.h).

#include <array>
#include <vector>

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

// A particle against an obstacle: the paper's 1-DOF constraint along the normal. The solve
// gives the particle the obstacle's normal velocity (z) and the position correction y moves it
// to `thickness` out of the surface; it stays free (with friction) in the tangent plane.
struct ObstacleContact {
  Index particle = 0;
  Vector3 normal = Vector3::UnitY();        // unit, out of the obstacle
  Vector3 point = Vector3::Zero();          // closest point of the obstacle's surface, m
  Vector3 surfaceVelocity = Vector3::Zero();  // of the obstacle at `point`, m/s
  double distance = 0.0;   // signed distance of the particle from the surface, m (< 0 inside)
  // From ObstacleCollider::checkStep: the signed distance at the end of the candidate step, m.
  double endDistance = 0.0;
  // With endDistance: the outward normal at the surface point nearest the particle's end
  // position (unit), which a particle found inside is put back along (ContactStage::holdInside).
  Vector3 endNormal = Vector3::UnitY();
  // From checkStep: the particle ended clear of the obstacle but its path over the step went
  // through it (a thin plate or wire, a corner clipped): held from the side it came from in the
  // step's retry, never put back where it ended.
  bool passedThrough = false;
  double thickness = 0.0;  // the obstacle's collision margin, m: where the particle is held
  double friction = 0.0;   // Coulomb coefficient (dimensionless)
  int obstacle = -1;       // the back end's index of the body, for the impulses it gets back
  bool pushesObstacle = false;  // the body is dynamic and coupled: the cloth pushes it back
};

// A spring along a fixed unit normal n acting on up to four particles with weights w_k:
//   gap = sum_k w_k n . x_k - n . p   (p a point moving with an obstacle, or none)
// It pushes the gap back to `rest` (stiffly) and damps the gap's rate strongly. Cloth-cloth
// proximity: a vertex against a triangle, w = (1, -b0, -b1, -b2) with the closest point's
// barycentric coordinates, or an edge against an edge, w = (1 - s, s, -(1 - t), -t). An
// obstacle's sharp feature against a cloth edge: w = (1 - s, s), p on the obstacle.
struct ContactSpring {
  std::array<Index, 4> particles{};
  std::array<double, 4> weights{};
  int count = 0;
  Vector3 normal = Vector3::UnitY();
  double gap = 0.0;   // at the start of the step, m
  double rest = 0.0;  // the thickness to keep, m
  int obstacle = -1;                    // body index for an obstacle spring, -1 for cloth-cloth
  // An obstacle spring on a body the cloth pushes back (dynamic, coupled): its force goes to the
  // body, and its response with it (body_response.h).
  bool pushesObstacle = false;
  // false: damping only (a pair the continuous test caught crossing in a rejected attempt,
  // still farther apart than `rest`: only its approach is stopped).
  bool stiff = true;
  // N/m: the least stiffness of an obstacle-edge spring, from the load its particles carried in
  // the last accepted step (contact_stage.h); 0 for the others.
  double loadStiffness = 0.0;
  // The obstacle's surface velocity at the contact point (m/s; 0 for cloth-cloth), and an
  // obstacle spring's Coulomb friction: its coefficient (0 for cloth-cloth springs and on a
  // moving body) and the normal load it bounds (N, the last accepted step's force on its
  // particles; 0 for cloth-cloth springs).
  double friction = 0.0;
  Vector3 obstacleVelocity = Vector3::Zero();
  double frictionLoad = 0.0;

  // n . (the obstacle's velocity at the contact point), m/s; 0 for cloth-cloth.
  double obstacleNormalVelocity() const { return normal.dot(obstacleVelocity); }
};

// Settings of the contact response; every one is reachable from ClothSettings.
struct ContactSettings {
  // Cloth-cloth contact of this cloth (with itself and with the other pieces of its mesh).
  // Off by default: a scene pays for it only where cloth can fold.
  bool selfContact = false;
  // Cloth thickness for cloth-cloth contact, m: close pairs are held this far apart. Pairs
  // that are closer than 1.5 thickness in the rest shape are never tested (they touch at rest).
  double thickness = 0.004;
  // Spring stiffness and damping as dimensionless multiples of the pair's effective mass m:
  // k = stiffness m / h^2 (N/m) and c = damping m / h (N s/m) for a step h. With damping 10,
  // one step removes ten elevenths of the pair's approach speed: the paper's strong damping.
  // The position correction y closes a spring's shortfall (contact_stage.h), so the stiffness
  // only has to hold what is left; a stiffer spring, whose force grows like 1/h^2, hands a
  // dynamic body impulses that grow like 1/h on small steps.
  double springStiffness = 1.0;
  // The same for the springs of obstacle edges, which carry the cloth hanging over a sharp
  // rim without a y (contact_stage.h): stiffness 10 lets one give way by g h^2 / 10 under its
  // share of weight (1 mm at 30 fps), within an obstacle's thickness. For bodies the cloth
  // pushes as well: handed to a 1 kg box explicitly once a step, a stiff spring's reaction threw
  // it out of the hammock scene; the body's implicit update takes the spring's response with it
  // (body_response.h).
  // That share is not what a rim carries: the cloth hanging over it pulls it in with its
  // tension, and at a box's corner (the drape's table) the load of two hanging sides meets on
  // one edge: 0.35 N there, 140 times the edge's weight at 48x48, more the finer the mesh (a
  // point load against a mass that shrinks with the spacing squared). So a spring is also at
  // least as stiff as the load its particles carried in the last step asks for to keep the edge
  // half the thickness out (ContactSpring::loadStiffness); without that, 10 m/h^2 held it only
  // at steps of 1/120 s, and the full step let the corner through (3 to 4 steps a frame at rest).
  double edgeSpringStiffness = 10.0;
  double springDamping = 10.0;
  // The fastest a spring on a body the cloth pushes closes what the position correction left of
  // its shortfall, m/s: a step of h works on at most this times h of it. A spring's force grows
  // like 1/h^2, so on the stepper's smallest steps (1/30720 s) the centimetre between a touching
  // edge and its rest asked for 300 m/s, and the reaction launched the hammock's 0.05 kg box at
  // 45 m/s. At 3 m/s (Box2D's contact push-out speed is the same) a step of 1/30 s works on up
  // to 10 cm, ten times an obstacle's thickness, so whole steps are as before. At 1 m/s the
  // 10 kg box took 8 steps a frame instead of 2.
  double maxPushSpeed = 3.0;
  // A contact is found when the particle is within this multiple of the obstacle's thickness,
  // so a particle resting on the surface does not flicker in and out of contact.
  double detectionFactor = 1.25;
  // Re-solves of one step after its candidate moved particles into an obstacle, each with the
  // new contacts added; after that the step is rejected and halved.
  int maxContactRounds = 3;
};

// What a step did with contact, for the profile and for the next step's release test.
struct ContactCounts {
  int obstacleContacts = 0;
  int springs = 0;        // cloth-cloth
  int edgeSprings = 0;    // obstacle features against cloth edges
};

}  // namespace largesteps::cloth
