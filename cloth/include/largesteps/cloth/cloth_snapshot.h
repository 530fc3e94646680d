#pragma once
// Everything a cloth carries from one frame to the next that changes its future, as plain data:
// taken between frames (Cloth::snapshot) and put into a cloth built the same way
// (Cloth::restore), after which the run continues bit for bit as if never interrupted.
//
// What is here and why (the rest of a cloth is rebuilt from its asset and settings, or is
// scratch that every step rewrites before reading):
//   ClothState      x, v, the last dv (the next solve's warm start), time (the wind and the
//                   obstacles are functions of it), the adaptive stepper's step size and its
//                   count of good steps towards the next doubling;
//   constraints     the user's pins, lines and planes: a moving anchor advances every step, and
//                   an anchor a game set by hand is known only here;
//   ContactMemory   what the contact stage remembers between steps (contact_stage.h): the
//                   release rule's flags, last step's contacts and their normal forces (the
//                   friction bound), the loads of the obstacle-edge springs (their next
//                   stiffness), which contacts slide and the way friction pushed them, and
//                   the positions before the last accepted step (which side of each other two
//                   touching layers were on).
// Not here, because nothing of them survives a frame: the stepper's stretch measures (taken
// afresh at the start of every frame), the integrators' matrices and solver buffers (the warm
// start is ClothState::lastVelocityChange), the multigrid levels (built from the matrix
// pattern alone), and the hierarchies over particles and triangles (built once, from the rest
// positions or those of the first query, so a restored cloth's obstacle tree has another shape;
// but their boxes are refitted to each query's positions, and what they return is a set that
// the narrow phases sort, so neither the shape nor the order of the candidates matters).

#include <string>
#include <vector>

#include "largesteps/cloth/cloth_state.h"
#include "largesteps/cloth/constraints.h"

namespace largesteps::cloth {

// The contact stage's memory between steps. Every per-particle list is empty before the stage
// first ran (a cloth without contact, or one that has not advanced yet), else n long.
struct ContactMemory {
  std::vector<char> released;           // (n) the constraint pulled: free while near and outside
  std::vector<char> wasContact;         // (n) a contact in the last accepted step
  std::vector<char> sliding;            // (n) friction could not hold it: sliding
  std::vector<double> lastNormalForce;  // (n) N, of the last accepted step's contact
  std::vector<double> edgeLoad;         // (n) N, the last step's largest obstacle-edge spring force
  Vector frictionDirection;             // (3n) unit, the way friction pushed a sliding particle
  Vector sideReference;                 // (3n) m, positions before the last accepted step
  std::vector<Index> releasedList;      // the particles flagged in `released`, in release order
  std::vector<Index> lastContacts;      // the particles flagged in `wasContact`, in contact order
};

struct ClothSnapshot {
  ClothState state;
  std::vector<ParticleConstraint> constraints;
  ContactMemory contact;
};

// Empty when `snapshot` fits a cloth of `particleCount` particles holding `constraints` (the
// same number, on the same particles, of the same kinds, in the same order: a snapshot moves
// anchors, it does not add or remove constraints), else a sentence saying what does not fit.
std::string checkSnapshot(const ClothSnapshot& snapshot, Index particleCount,
                          const std::vector<ParticleConstraint>& constraints);

}  // namespace largesteps::cloth
