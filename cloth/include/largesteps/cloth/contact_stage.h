#pragma once
// The contact stage of a step (the paper's section 6, with Bridson et al.'s continuous test):
//   detect   at an accepted state: the particles near obstacles become contacts (unless their
//            constraint last pulled: released), cloth edges near sharp obstacle features get
//            springs, and close cloth-cloth pairs get stiff, strongly damped springs;
//   inputsFor one attempt of size h: the user's constraints plus one constraint per contact
//            (z matches the obstacle's normal velocity; a sticking contact is held in all
//            three directions, moving with the surface), the position correction y that puts
//            contacts back at the thickness and pushes close pairs apart, and the spring and
//            sliding-friction terms the integrator adds to A and b;
//   check    a candidate that passed the stepper's checks: particles that moved into an
//            obstacle become contacts and the step is solved again at the same size; a cloth
//            edge through an obstacle or a triangle crossing another rejects the step, which
//            is halved like a step that stretched too far;
//   accept   an accepted step: the constraint impulses decide which contacts pull (released
//            next time), give the normal forces friction is bounded by, and go back to the
//            obstacles as impulses (two-way coupling); the obstacle-edge springs' forces are
//            the loads the next step's edge springs must hold (ContactSettings::
//            edgeSpringStiffness).
//
// Friction is Coulomb's, with static friction exact: a sticking contact stays stuck while the
// tangential impulse holding it is within mu times the normal impulse, and slides from the
// next step when it is not; a sliding one feels mu |f_n| against its slip and sticks again
// when its slip stops or reverses within a step. A new contact sticks when friction can stop
// its slip within the step.
// Everything runs on the calling thread in a fixed order, so results do not depend on threads.

#include <memory>
#include <utility>
#include <vector>

#include "largesteps/cloth/cloth_snapshot.h"
#include "largesteps/cloth/collider.h"
#include "largesteps/cloth/contact_response.h"
#include "largesteps/cloth/integrator.h"
#include "largesteps/cloth/self_contact.h"

namespace largesteps::cloth {

class ContactStage {
 public:
  // Inside: only particles inside an obstacle's shape, or edges through it between particles
  // in its margin, are wrong with the candidate, and the caller asked for the cheaper fix
  // (check's `deferIfOutside`): holdInside() puts them back.
  enum class Outcome { Clear, NewContacts, Inside, Crossing };

  void setObstacles(ObstacleCollider* obstacles) { obstacles_ = obstacles; }
  ObstacleCollider* obstacles() const { return obstacles_; }
  // Also builds the narrow phase's per-asset tables for `asset` and sizes the queries' scratch
  // at the cloth's `positions` with cloth-cloth contact's `thickness` (m), rather than in the
  // first frame.
  void setHierarchy(std::unique_ptr<TriangleHierarchy> hierarchy, const ClothAsset& asset,
                    const Vector& positions, double thickness);
  bool hasHierarchy() const { return hierarchy_ != nullptr; }
  bool active(const ContactSettings& settings) const {
    return obstacles_ != nullptr || (settings.selfContact && hierarchy_ != nullptr);
  }

  void detect(const StepInputs& inputs, const ContactSettings& settings, const ClothState& state);
  StepInputs inputsFor(const StepInputs& inputs, const ContactSettings& settings,
                       const ClothState& state, double stepSize);
  // `deferIfOutside`: the frame budget cannot pay for another solve, so particles that entered
  // an obstacle's margin but stayed outside its shape (nothing inside it, nothing through it)
  // are held from the next step instead of solving this one again, as released particles that
  // come back always are; deferredCount() says how many the last check deferred. When the
  // only other fault is particles inside an obstacle's shape, each by less than twice its
  // spacing and none on a body the cloth pushes, or edges through the shape between particles
  // in the margin, the outcome is Inside.
  Outcome check(const StepInputs& inputs, const ContactSettings& settings, const ClothState& start,
                const ClothState& candidate, double stepSize, int round,
                bool deferIfOutside = false);
  int deferredCount() const { return deferred_; }
  // After Inside, the cheaper fix for the particles inside and for those the check let stay in
  // the margin nearer than the same depth: each is put back at 0.75 of the obstacle's
  // thickness along the normal at its end position, its velocity into the obstacle taken away
  // (an inelastic contact), and held from the next step. `held` gets a plane
  // constraint for each, which strain limiting must respect; the caller limits the strain
  // again and checks the candidate once more. Returns how many were put back.
  int holdInside(ClothState& candidate, std::vector<ParticleConstraint>& held);
  // When the fixed candidate would not do (its strain, or what the second check found): the
  // particles put back and those the last check found entering become contacts of a re-solve
  // of the same size (NewContacts) or, after the last round or with none to hold, reject the
  // step (Crossing).
  Outcome solveAgainWithEntering(const ContactSettings& settings, int round);
  // Forgets what was found for the attempt's size (contacts forced by check); call when the
  // step size changes.
  void discardAttempt() {
    forced_.clear();
    heldInside_.clear();
  }
  // `limiterMoves` (3n, m; null: none): what the strain limiter moved each particle by in this
  // step; a pushed body follows the moves its contacts made into it
  // (StepInputs::contactsMoveBodies).
  void accept(const StepInputs& inputs, const ContactSettings& settings, const ClothState& start,
              const ClothState& candidate, double stepSize, const Vector* limiterMoves);

  // What the stage remembers from one step to the next (cloth_snapshot.h), and setting it
  // back; the caller has checked the sizes (checkSnapshot). An empty memory makes the stage
  // as new.
  ContactMemory memory() const;
  void restoreMemory(const ContactMemory& memory);

  ContactCounts counts() const;
  // Whether the last attempt's contacts or springs push a dynamic, coupled body.
  bool pushesBodies() const { return pushesBodies_; }
  // Whether the last detect found the cloth within reach of a body it pushes.
  bool nearPushedBody() const { return nearPushedBody_; }
  // Particles inside an obstacle's shape (deeper than its thickness); 0 without obstacles.
  int penetrations(const Vector& positions, double time) const;

 private:
  void resize(Index particleCount);
  void collectContacts();
  void buildCorrection(const StepInputs& inputs);
  // The pushed bodies follow their contacts' moves into them by the strain limiter (accept).
  void moveBodiesWithLimiter(const Vector& limiterMoves, double h);

  ObstacleCollider* obstacles_ = nullptr;
  std::unique_ptr<TriangleHierarchy> hierarchy_;
  SelfContact selfContact_;

  // Per particle.
  std::vector<char> userConstrained_, inContact_, released_, nearObstacle_, wasContact_;
  std::vector<double> lastNormalForce_;  // N, of the last accepted step's constraint
  // N: the largest force an obstacle-edge spring on one of the particle's edges carried at the
  // end of the last accepted step (what the next step's springs are made stiff enough to hold).
  std::vector<double> edgeLoad_;
  std::vector<char> sliding_;
  Vector frictionDirection_;  // 3n: unit direction friction pushed a particle that began to slide
  std::vector<int> springCount_;
  Vector sideReference_;  // positions before the last accepted step

  // Found at the accepted state.
  std::vector<ObstacleContact> found_;     // from the back end
  std::vector<ObstacleContact> detected_;  // after the release rule
  std::vector<ContactSpring> edgeSprings_, selfSprings_;
  std::vector<std::pair<Index, Index>> trianglePairs_;
  // The end positions and box growth (m) of the last swept query, whose pairs trianglePairs_
  // holds until the next query (detect takes them when the state is that end).
  Vector sweptPairsEnd_;
  double sweptPairsMargin_ = 0.0;
  std::vector<Index> releasedList_, lastContacts_, previousContacts_;
  int deferred_ = 0;
  std::vector<Index> unreleased_;  // released particles check() saw come back, held from next step
  // Added by check for the retries of the same step.
  std::vector<ObstacleContact> forced_, entering_;
  std::vector<ObstacleContact> heldInside_;  // the particles holdInside put back
  // Those the last check let stay in an obstacle's margin (deferred or released): holdInside
  // lifts the ones nearer than its depth too.
  std::vector<ObstacleContact> nearSurface_;
  std::vector<ContactSpring> crossingSprings_;

  // The attempt's inputs.
  std::vector<ParticleConstraint> stepConstraints_;
  std::vector<ObstacleContact> contacts_;
  std::vector<FrictionTerm> friction_;
  std::vector<char> sticking_;  // per contact of the attempt
  std::vector<Vector3> slipDirection_;  // per contact: the slip direction friction opposed
  std::vector<ContactSpring> springs_;
  Vector correction_, impulse_;
  // The cloth-cloth springs' share of correction_ (buildCorrection).
  Vector clothCorrection_;
  ContactTerms terms_;
  bool pushesBodies_ = false;
  bool nearPushedBody_ = false;
  // accept's scratch: where each obstacle spring pushed (m), and each particle's contact (-1).
  std::vector<Vector3> springPoints_;
  std::vector<char> movesBody_;  // per contact: on a body the cloth pushes (StepInputs)
  // accept's scratch: per pushed body, the limiter's moves into it (m) and how many.
  struct BodyMove {
    int obstacle = -1;
    Vector3 sum = Vector3::Zero();
    int count = 0;
  };
  std::vector<BodyMove> bodyMoves_;
  std::vector<int> contactOf_;
};

}  // namespace largesteps::cloth
