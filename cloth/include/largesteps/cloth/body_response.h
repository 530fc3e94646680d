#pragma once
// The cloth's response to a body it pushes, for coupling that holds light bodies.
//
// The step holds each contact particle to the body's velocity as the step assumed it and
// returns the constraint impulses to the body (two-way coupling). Updated explicitly from those
// impulses alone, a body much lighter than the cloth it lies on overshoots: the impulse of a
// step grows with the body's velocity by about the cloth's h c + h^2 k at the contacts, which
// for a 0.05 kg box in a hammock is many times its mass, so the box was thrown out. The back
// end instead updates the body implicitly, with this response as the slope of the impulse
// against the body's velocity (bullet_obstacles.h, endStep).
//
// The response gathered is the block of the step's matrix A (the paper's equation 15) over the
// contacts' constrained directions: P_p A_pq P_q for contact particles p and q on the same body,
// P = n n^T for a sliding contact and the identity for a sticking one; a sliding contact's
// friction damper, h D across the normal at its point; and, for each obstacle spring on the
// body, its h c + h^2 k n n^T at its point. That is the response with the cloth
// around the contacts held still. The true response lets that cloth move too (a Schur
// complement of A, which needs solves), so it is smaller: the body then sees the cloth a little
// heavier and stiffer than it is, which damps the coupling rather than pumping it.

#include <vector>

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/collider.h"
#include "largesteps/cloth/contact.h"
#include "largesteps/cloth/contact_response.h"

namespace largesteps::cloth {

struct BodyResponseInputs {
  const BlockSparseMatrix& system;  // the accepted step's A
  const std::vector<ObstacleContact>& contacts;
  const std::vector<char>& sticking;  // per contact: held in all three directions
  const std::vector<FrictionTerm>& friction;  // per contact: a sliding one's damper
  // The obstacle springs of the step, with their points (m) on the cloth at the step's end.
  const std::vector<ContactSpring>& springs;
  const std::vector<Vector3>& springPoints;
  const ContactSettings& settings;
  const std::vector<double>& masses;  // kg per particle
  double stepSize = 0.0;              // s
};

// Gives `obstacles` (addResponse) the response of every body the contacts and springs push
// (pushesObstacle). `contactOf` is scratch, one entry per particle, -1 on entry and on return.
void addBodyResponse(const BodyResponseInputs& inputs, std::vector<int>& contactOf,
                     ObstacleCollider& obstacles);

}  // namespace largesteps::cloth
