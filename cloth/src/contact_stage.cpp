#include "largesteps/cloth/contact_stage.h"

#include <algorithm>
#include <cmath>

#include "largesteps/cloth/body_response.h"

namespace largesteps::cloth {

namespace {
// Where holdInside puts a particle back, as a fraction of the obstacle's thickness: well out in
// the margin, so that the cloth's edges between such particles clear a curved surface (on a
// 6 cm leg an edge of 4 cm sags 3.4 mm towards it), and within it, so that the particle is held
// from the next step. Measured on the cape under five work clocks (1045 frames on a 1 ms
// budget): 0.5 left 30 frames over, 0.75 left 25; 0.9 left 32, and once drove a frame to the
// smallest step (where two bodies pinch the cape, the next step's y pushed such particles
// into the other's margin and every size crossed); solving again instead, 46.
constexpr double kHeldDepth = 0.75;

// Whether holdInside lifts a particle that ended in an obstacle's margin, outside its shape:
// when it is nearer than the put-back depth, and on the side it came from (its normal at the
// end agrees with the one at the start: a particle that went past a thin limb is not lifted out
// on the far side).
// How far holdInside moves a particle along its end normal, m.
double liftOf(const ObstacleContact& contact) {
  return kHeldDepth * contact.thickness - contact.endDistance;
}

bool lifted(const ObstacleContact& contact) {
  return liftOf(contact) > 0.0 && contact.normal.dot(contact.endNormal) > 0.0;
}

// An obstacle-edge spring gives way by at most this share of its rest gap (the obstacle's
// thickness) under the load of the last step (see inputsFor).
constexpr double kEdgeLoadGive = 0.5;

// The gap y restores (see buildCorrection).
double correctionTarget(const ContactSpring& spring) {
  return spring.obstacle >= 0 ? 0.0 : spring.rest;
}

}  // namespace

void ContactStage::resize(Index particleCount) {
  if (static_cast<Index>(inContact_.size()) == particleCount)
    return;
  const auto size = static_cast<std::size_t>(particleCount);
  userConstrained_.assign(size, 0);
  inContact_.assign(size, 0);
  released_.assign(size, 0);
  nearObstacle_.assign(size, 0);
  wasContact_.assign(size, 0);
  lastNormalForce_.assign(size, 0.0);
  edgeLoad_.assign(size, 0.0);
  sliding_.assign(size, 0);
  frictionDirection_.setZero(3 * particleCount);
  springCount_.assign(size, 0);
  contactOf_.assign(size, -1);
  correction_.setZero(3 * particleCount);
  clothCorrection_.setZero(3 * particleCount);
  impulse_.setZero(3 * particleCount);
  releasedList_.clear();
  lastContacts_.clear();
}

void ContactStage::setHierarchy(std::unique_ptr<TriangleHierarchy> hierarchy,
                                const ClothAsset& asset, const Vector& positions,
                                double thickness) {
  hierarchy_ = std::move(hierarchy);
  sweptPairsEnd_.resize(0);  // the pairs were the old tree's
  if (hierarchy_ == nullptr)
    return;
  // The narrow phase's per-asset tables (O(triangles) times a star's size squared) and the
  // first touch of the query's and the narrow phase's scratch, by one query at `positions`, are
  // paid here, by the cloth's set-up: in a 64x64 drape's first frame they cost about 6 ms of
  // its collide stage (the scratch alone 1.5 ms).
  selfContact_.prepare(asset);
  hierarchy_->sweptPairs(positions, positions, std::max(1e-6, 0.5 * thickness), trianglePairs_);
  selfContact_.findSprings(asset, trianglePairs_, positions, positions, thickness, selfSprings_);
  selfContact_.findCrossings(asset, trianglePairs_, positions, positions, thickness,
                             crossingSprings_);
  selfSprings_.clear();
  crossingSprings_.clear();
}

void ContactStage::detect(const StepInputs& inputs, const ContactSettings& settings,
                          const ClothState& state) {
  resize(inputs.asset.particleCount());
  if (sideReference_.size() != state.positions.size())
    sideReference_ = state.positions;
  std::fill(userConstrained_.begin(), userConstrained_.end(), 0);
  for (const ParticleConstraint& constraint : inputs.constraints)
    userConstrained_[constraint.particle] = 1;

  found_.clear();
  edgeSprings_.clear();
  if (obstacles_ != nullptr) {
    obstacles_->findContacts(inputs.asset, state.positions, state.time, settings.detectionFactor,
                             found_, edgeSprings_);
  }
  const auto pushes = [](const auto& contact) { return contact.pushesObstacle; };
  nearPushedBody_ = std::any_of(found_.begin(), found_.end(), pushes) ||
                    std::any_of(edgeSprings_.begin(), edgeSprings_.end(), pushes);
  // The release rule: a particle whose constraint pulled it towards the obstacle in its last
  // step stays free while it is within the detection distance and outside the shape.
  for (const ObstacleContact& contact : found_)
    nearObstacle_[contact.particle] = 1;
  std::erase_if(releasedList_, [&](Index p) {
    if (released_[p] && nearObstacle_[p])
      return false;
    released_[p] = 0;
    return true;
  });
  detected_.clear();
  for (const ObstacleContact& contact : found_) {
    const Index p = contact.particle;
    nearObstacle_[p] = 0;
    if (userConstrained_[p] || (released_[p] && contact.distance > 0.0))
      continue;
    detected_.push_back(contact);
  }

  selfSprings_.clear();
  if (settings.selfContact && hierarchy_ != nullptr) {
    // Boxes grown by half the thickness each pair whenever their triangles may be closer than
    // the thickness. After an accepted step the state is the candidate the last crossing check
    // swept to, whose pairs were gathered with the same growth around boxes that hold the
    // state's: they are a superset, which findSprings filters by the exact boxes to the same
    // springs, so one query of the tree serves both.
    const bool swept = sweptPairsEnd_.size() == state.positions.size() &&
                       sweptPairsMargin_ >= 0.5 * settings.thickness &&
                       (sweptPairsEnd_.array() == state.positions.array()).all();
    if (!swept)
      hierarchy_->proximityPairs(state.positions, 0.5 * settings.thickness, trianglePairs_);
    selfContact_.findSprings(inputs.asset, trianglePairs_, state.positions, sideReference_,
                             settings.thickness, selfSprings_);
  }
  forced_.clear();
  unreleased_.clear();
  heldInside_.clear();
  crossingSprings_.clear();
}

void ContactStage::collectContacts() {
  contacts_ = detected_;
  contacts_.insert(contacts_.end(), forced_.begin(), forced_.end());
  std::fill(inContact_.begin(), inContact_.end(), 0);
  for (const ObstacleContact& contact : contacts_)
    inContact_[contact.particle] = 1;
  for (std::size_t p = 0; p < userConstrained_.size(); ++p)
    inContact_[p] = static_cast<char>(inContact_[p] | userConstrained_[p]);
}

void ContactStage::buildCorrection(const StepInputs& inputs) {
  // y of the springs: each stiff spring short of its target moves its particles apart along
  // its normal, shared by mass (w_k m / m_k of the shortfall), so the gap would close exactly;
  // a particle in several springs takes the average. A cloth-cloth spring's target is its rest
  // gap. An obstacle-edge spring's is touching (gap 0): the rest of the way is its force, since
  // a y there holds the edge's particles in place while gravity keeps pulling their velocities
  // down (a sheet at rest on a box's rim kept 0.1 m/s in its velocities).
  correction_.setZero();
  clothCorrection_.setZero();
  std::fill(springCount_.begin(), springCount_.end(), 0);
  for (const ContactSpring& spring : springs_) {
    if (!spring.stiff || spring.gap >= correctionTarget(spring))
      continue;
    for (int k = 0; k < spring.count; ++k)
      ++springCount_[spring.particles[k]];
  }
  for (const ContactSpring& spring : springs_) {
    if (!spring.stiff || spring.gap >= correctionTarget(spring))
      continue;
    const double mass = effectiveMass(spring, inputs.masses);
    const double shortfall = correctionTarget(spring) - spring.gap;
    for (int k = 0; k < spring.count; ++k) {
      const Index p = spring.particles[k];
      const Vector3 share =
          (spring.weights[k] * mass / inputs.masses[p] * shortfall / springCount_[p]) *
          spring.normal;
      particle(correction_, p) += share;
      if (spring.obstacle < 0)
        particle(clothCorrection_, p) += share;
    }
  }
  // The user's constraints hold exactly: y only moves a constrained particle in its free
  // directions (the filter S_i of constraints.h).
  for (const ParticleConstraint& constraint : inputs.constraints) {
    auto block = particle(correction_, constraint.particle);
    block = (Matrix3::Identity() - constraint.constrainedProjector()) * Vector3(block);
  }
  // A contact is put back at the thickness along its normal (the paper's y); the springs keep
  // only their tangential share there, unless a cloth-cloth spring lifts it farther: a particle
  // of an upper layer that sank within the detection distance of the ground it lies above must
  // stay a thickness above the lower layer, not be set at the ground's thickness beside it
  // (that made the layers coplanar, a crossing, and drove the fold scene to a tenth of the
  // step: about ten steps a frame instead of 1.3).
  for (const ObstacleContact& contact : contacts_) {
    auto block = particle(correction_, contact.particle);
    const Vector3 tangential = Vector3(block) - contact.normal * contact.normal.dot(block);
    const double clothLift = contact.normal.dot(particle(clothCorrection_, contact.particle));
    const double lift = contact.thickness - contact.distance;
    block = tangential + (clothLift > 0.0 ? std::max(lift, clothLift) : lift) * contact.normal;
  }
}

StepInputs ContactStage::inputsFor(const StepInputs& inputs, const ContactSettings& settings,
                                   const ClothState& state, double stepSize) {
  const double h = stepSize;
  collectContacts();
  springs_ = edgeSprings_;
  for (ContactSpring& spring : springs_) {
    // Stiff enough to hold the load of the last step with the edge half the thickness out, at
    // any step size: the m/h^2 stiffness alone holds it only on small steps. On a body the cloth
    // pushes too, since the body's update is implicit in the springs' response (body_response.h):
    // with the soft springs of the explicit coupling the hammock's boxes sank into triangles
    // lying over their corners, and every such step was halved (the 10 kg box at 24 to 46
    // steps a frame, 3 to 5 with these).
    double load = 0.0;
    for (int k = 0; k < spring.count; ++k)
      load = std::max(load, edgeLoad_[spring.particles[k]]);
    spring.loadStiffness = load / (kEdgeLoadGive * spring.rest);
    spring.frictionLoad = load;
  }
  springs_.insert(springs_.end(), selfSprings_.begin(), selfSprings_.end());
  springs_.insert(springs_.end(), crossingSprings_.begin(), crossingSprings_.end());

  // One constraint per contact, whose anchor starts at the particle and moves with the
  // obstacle's surface: a plane constraint (z = n n^T (v_obstacle - v0)) for a sliding or
  // frictionless contact, a pin (z = v_obstacle - v0) for a sticking one.
  stepConstraints_ = inputs.constraints;
  friction_.clear();
  sticking_.clear();
  slipDirection_.clear();
  for (const ObstacleContact& contact : contacts_) {
    const Index p = contact.particle;
    const double mass = inputs.masses[p];
    const Vector3 relative = particle(state.velocities, p) - contact.surfaceVelocity;
    const Vector3 slip = relative - contact.normal * contact.normal.dot(relative);
    // The normal force bounding friction: the last step's; for a new contact, the force that
    // stops its approach and holds its external load.
    double normalForce = lastNormalForce_[p];
    bool stick = !sliding_[p];
    if (!wasContact_[p]) {
      normalForce = mass * std::max(0.0, -contact.normal.dot(relative)) / h +
                    std::max(0.0, -contact.normal.dot(particle(inputs.externalForce, p)));
      stick = mass * slip.norm() <= contact.friction * normalForce * h;
    }
    stick = stick && contact.friction > 0.0;

    ParticleConstraint constraint;
    constraint.particle = p;
    constraint.kind = stick ? ConstraintKind::Pin : ConstraintKind::Plane;
    constraint.axis = contact.normal;
    constraint.anchor = particle(state.positions, p);
    constraint.anchorVelocity = contact.surfaceVelocity;
    stepConstraints_.push_back(constraint);

    const Vector3 direction = slip.norm() > 1e-9
                                  ? Vector3(slip.normalized())
                                  : Vector3(-particle(frictionDirection_, p));
    sticking_.push_back(stick ? 1 : 0);
    slipDirection_.push_back(direction);
    friction_.push_back(stick ? FrictionTerm{}
                              : slidingFriction(contact, normalForce, slip, direction));
  }
  buildCorrection(inputs);
  pushesBodies_ =
      std::any_of(contacts_.begin(), contacts_.end(),
                  [](const ObstacleContact& contact) { return contact.pushesObstacle; }) ||
      std::any_of(edgeSprings_.begin(), edgeSprings_.end(),
                  [](const ContactSpring& spring) { return spring.pushesObstacle; });

  terms_.settings = &settings;
  terms_.springs = &springs_;
  terms_.contacts = &contacts_;
  terms_.friction = &friction_;
  terms_.constraintImpulse = &impulse_;
  terms_.system = nullptr;  // the integrator's, once it has solved
  // Where the cloth pushes a body that follows the limiter (by a contact or an obstacle
  // spring), which contacts the limiter moves like free particles.
  const bool follows = pushesBodies_ && obstacles_ != nullptr && obstacles_->movesBodies();
  movesBody_.clear();
  for (const ObstacleContact& contact : contacts_)
    movesBody_.push_back(follows && contact.pushesObstacle ? 1 : 0);
  return StepInputs{inputs.asset,    inputs.forces,  inputs.masses,  inputs.externalForce,
                    stepConstraints_, correction_,   inputs.solver,  inputs.threads,
                    &terms_,         inputs.air,     inputs.strainBounds,
                    follows ? &movesBody_ : nullptr};
}

ContactStage::Outcome ContactStage::check(const StepInputs& inputs,
                                          const ContactSettings& settings,
                                          const ClothState& start, const ClothState& candidate,
                                          double stepSize, int round, bool deferIfOutside) {
  Outcome outcome = Outcome::Clear;
  deferred_ = 0;
  if (obstacles_ != nullptr) {
    entering_.clear();
    const int edgesThrough =
        obstacles_->checkStep(inputs.asset, start.positions, candidate.positions, start.time,
                              stepSize, inContact_, entering_);
    // A particle released this step that came back within the thickness but stayed outside
    // the shape is fine as it is: it is held again from the next step, without a re-solve of
    // this one (such particles caused most of the fold scene's re-solves, and one in ten
    // steps of a drape). Not on a body the cloth pushes: there the re-solve carries the load
    // that keeps the explicit coupling calm (the hammock's box was thrown without it).
    // Under a budget that cannot pay for the re-solve, the same goes for any particle that
    // entered the margin and stayed outside the shape.
    nearSurface_.clear();
    std::erase_if(entering_, [&](const ObstacleContact& contact) {
      if (contact.endDistance < 0.0 || contact.passedThrough || contact.pushesObstacle)
        return false;
      if (!released_[contact.particle]) {
        if (!deferIfOutside)
          return false;
        ++deferred_;
      }
      unreleased_.push_back(contact.particle);
      nearSurface_.push_back(contact);
      return true;
    });
    // Put back instead of solved again: particles less than twice their spacing deep (the
    // edges through the obstacle are theirs, mostly; the caller checks the fixed candidate
    // again).
    const auto shallow = [&](const ObstacleContact& contact) {
      const double lift = liftOf(contact);
      return !contact.pushesObstacle && !contact.passedThrough &&
             lift * lift <= 4.0 * inputs.asset.lumpedAreas()[contact.particle];
    };
    // Also when nothing is inside but an edge between particles near the surface passes
    // through (a chord of a thin limb: on the cape's arms, edges 4 cm long between particles
    // 1.5 and 4.6 mm out dipped 5.6 mm in), which lifting those particles clears.
    const bool liftable =
        !entering_.empty() ||
        (edgesThrough > 0 && std::any_of(nearSurface_.begin(), nearSurface_.end(), lifted));
    if (deferIfOutside && liftable && std::all_of(entering_.begin(), entering_.end(), shallow))
      return Outcome::Inside;
    if (!entering_.empty() && round < settings.maxContactRounds)
      return solveAgainWithEntering(settings, round);
    if (!entering_.empty() || edgesThrough > 0)
      outcome = Outcome::Crossing;
  }
  if (settings.selfContact && hierarchy_ != nullptr) {
    // The continuous test counts touching within its tolerance (1e-6 m) as crossing; the boxes
    // are grown by half the thickness so that the next detect can take these pairs (above).
    sweptPairsMargin_ = std::max(1e-6, 0.5 * settings.thickness);
    hierarchy_->sweptPairs(start.positions, candidate.positions, sweptPairsMargin_,
                           trianglePairs_);
    sweptPairsEnd_ = candidate.positions;
    if (selfContact_.findCrossings(inputs.asset, trianglePairs_, start.positions,
                                   candidate.positions, settings.thickness,
                                   crossingSprings_) > 0)
      outcome = Outcome::Crossing;
  }
  return outcome;
}

ContactStage::Outcome ContactStage::solveAgainWithEntering(const ContactSettings& settings,
                                                           int round) {
  // The particles put back, if any, are solved for too: a re-solve starts from the step's
  // start, where they are not.
  entering_.insert(entering_.end(), heldInside_.begin(), heldInside_.end());
  heldInside_.clear();
  // Nothing to hold (only edges through the shape, between particles none of which could be
  // lifted): what the checks found is still there.
  if (entering_.empty() || round >= settings.maxContactRounds)
    return Outcome::Crossing;
  forced_.insert(forced_.end(), entering_.begin(), entering_.end());
  unreleased_.clear();
  return Outcome::NewContacts;
}

int ContactStage::holdInside(ClothState& candidate, std::vector<ParticleConstraint>& held) {
  heldInside_ = entering_;
  // The particles the check let stay in the margin nearer than the put-back depth are lifted
  // with them: an edge from a put-back particle to one just outside the surface still passes
  // through a thin limb (the cape's arms), and such a step was solved again.
  for (const ObstacleContact& contact : nearSurface_) {
    if (lifted(contact))
      heldInside_.push_back(contact);
  }
  nearSurface_.clear();
  for (const ObstacleContact& contact : heldInside_) {
    const Index p = contact.particle;
    const Vector3& normal = contact.endNormal;
    particle(candidate.positions, p) += liftOf(contact) * normal;
    auto velocity = particle(candidate.velocities, p);
    const double approach = normal.dot(velocity - contact.surfaceVelocity);  // m/s, < 0 inward
    if (approach < 0.0)
      velocity -= approach * normal;
    ParticleConstraint plane;
    plane.particle = p;
    plane.kind = ConstraintKind::Plane;
    plane.axis = normal;
    plane.anchor = particle(candidate.positions, p);
    plane.anchorVelocity = contact.surfaceVelocity;
    held.push_back(plane);
    unreleased_.push_back(p);
  }
  entering_.clear();
  return static_cast<int>(heldInside_.size());
}

void ContactStage::accept(const StepInputs& inputs, const ContactSettings& settings,
                          const ClothState& start, const ClothState& candidate, double stepSize,
                          const Vector* limiterMoves) {
  const double h = stepSize;
  for (Index p : unreleased_)
    released_[p] = 0;
  unreleased_.clear();
  heldInside_.clear();
  for (Index p : lastContacts_)
    wasContact_[p] = 0;
  previousContacts_.swap(lastContacts_);
  lastContacts_.clear();
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    const ObstacleContact& contact = contacts_[k];
    const Index p = contact.particle;
    // The constraint's impulse (N s): along the normal, positive pushes the particle out;
    // across it (a sticking contact only), what held it.
    const Vector3 impulse = particle(impulse_, p);
    const double normalImpulse = contact.normal.dot(impulse);
    const double pushing = std::max(0.0, normalImpulse);
    wasContact_[p] = 1;
    lastContacts_.push_back(p);
    lastNormalForce_[p] = pushing / h;
    // Released when it pulled; a contact that pushed (one check() added, say) is held again.
    if (normalImpulse < 0.0 && !released_[p])
      releasedList_.push_back(p);
    released_[p] = normalImpulse < 0.0 ? 1 : 0;
    Vector3 friction = Vector3::Zero();  // impulse on the particle, N s
    const Vector3 relative = particle(candidate.velocities, p) - contact.surfaceVelocity;
    if (sticking_[k]) {
      friction = impulse - normalImpulse * contact.normal;
      const double bound = contact.friction * pushing;
      if (friction.norm() > bound) {
        // Static friction cannot hold it: it slides from the next step, friction pushing the
        // way the constraint did, at the Coulomb bound. Over this step the constraint held it
        // all the same, so the body feels all of what the particle felt: given only the bound,
        // the body was dragged less than the cloth it dragged, and the difference kept the
        // hammock's light balls spinning (1.1 m/s at their surface after 10 s at 24x24; with
        // the whole impulse they rest, tested).
        sliding_[p] = 1;
        particle(frictionDirection_, p) = friction.normalized();
      }
    } else {
      const FrictionTerm& term = friction_[k];
      friction = h * (term.force - term.damping * relative);
      const Vector3 slip = relative - contact.normal * contact.normal.dot(relative);
      // Stopped or reversed within the step: friction could hold it, so it sticks again.
      sliding_[p] = slip.dot(slipDirection_[k]) > 0.0 ? 1 : 0;
    }
    if (obstacles_ == nullptr || contact.obstacle < 0)
      continue;
    // The obstacle feels the opposite of what it gave the particle.
    obstacles_->addImpulse(contact.obstacle, contact.point,
                           -(pushing * contact.normal + friction));
  }
  // A particle that left contact starts afresh when it comes back.
  for (Index p : previousContacts_) {
    if (!wasContact_[p])
      sliding_[p] = 0;
  }
  std::fill(edgeLoad_.begin(), edgeLoad_.end(), 0.0);
  if (obstacles_ != nullptr) {
    springPoints_.assign(springs_.size(), Vector3::Zero());
    // springs_ begins with the attempt's edge springs, which carry their load stiffness.
    for (std::size_t s = 0; s < edgeSprings_.size(); ++s) {
      const ContactSpring& spring = springs_[s];
      const double force = springForceAtEnd(spring, settings, h, inputs.masses, start.positions,
                                            candidate.positions, candidate.velocities);
      for (int k = 0; k < spring.count; ++k) {
        double& load = edgeLoad_[spring.particles[k]];
        load = std::max(load, force);
      }
      Vector3 point = Vector3::Zero();
      for (int k = 0; k < spring.count; ++k)
        point += spring.weights[k] * particle(candidate.positions, spring.particles[k]);
      springPoints_[s] = point;
      // The cloth side's weights sum to one, so the cloth got h force n; the obstacle the
      // opposite.
      obstacles_->addImpulse(spring.obstacle, point, -(h * force) * spring.normal);
    }
    if (pushesBodies_ && terms_.system != nullptr) {
      // With the impulses, how they grow with the bodies' velocities, for a back end that
      // moves the bodies implicitly (body_response.h).
      addBodyResponse({*terms_.system, contacts_, sticking_, friction_, springs_, springPoints_,
                       settings, inputs.masses, h},
                      contactOf_, *obstacles_);
    }
  }
  if (obstacles_ != nullptr) {
    obstacles_->endStep(candidate.time);
    if (pushesBodies_ && limiterMoves != nullptr)
      moveBodiesWithLimiter(*limiterMoves, h);
  }
  sideReference_ = start.positions;
}

void ContactStage::moveBodiesWithLimiter(const Vector& limiterMoves, double h) {
  // The limiter moved a contact on a pushed body into it (along -n) where the cloth could not
  // otherwise stay within its strain bounds: an inextensible sheet carrying the body. The body
  // goes with its contacts, by their mean move into it, in position and over the rest of the
  // frame in velocity (the particles got the same move / h).
  bodyMoves_.clear();
  const auto add = [&](int obstacle, const Vector3& normal, const Vector3& move) {
    const double into = -normal.dot(move);
    if (!(into > 0.0))
      return;
    auto found = std::find_if(bodyMoves_.begin(), bodyMoves_.end(),
                              [&](const BodyMove& entry) { return entry.obstacle == obstacle; });
    if (found == bodyMoves_.end()) {
      bodyMoves_.push_back(BodyMove{obstacle});
      found = bodyMoves_.end() - 1;
    }
    found->sum -= into * normal;
    ++found->count;
  };
  for (const ObstacleContact& contact : contacts_) {
    if (contact.pushesObstacle && contact.obstacle >= 0 && !released_[contact.particle])
      add(contact.obstacle, contact.normal, particle(limiterMoves, contact.particle));
  }
  // The obstacle springs too (an edge or a corner of the body held by the cloth's side), by
  // the move of their point on the cloth.
  for (const ContactSpring& spring : edgeSprings_) {
    if (!spring.pushesObstacle || spring.obstacle < 0)
      continue;
    Vector3 move = Vector3::Zero();
    for (int k = 0; k < spring.count; ++k)
      move += spring.weights[k] * particle(limiterMoves, spring.particles[k]);
    add(spring.obstacle, spring.normal, move);
  }
  for (const BodyMove& move : bodyMoves_)
    obstacles_->moveBody(move.obstacle, move.sum / move.count, h);
}

ContactCounts ContactStage::counts() const {
  ContactCounts counts;
  counts.obstacleContacts = static_cast<int>(contacts_.size());
  counts.springs = static_cast<int>(selfSprings_.size());
  counts.edgeSprings = static_cast<int>(edgeSprings_.size());
  return counts;
}

int ContactStage::penetrations(const Vector& positions, double time) const {
  return obstacles_ != nullptr ? obstacles_->countPenetrations(positions, time) : 0;
}

}  // namespace largesteps::cloth
