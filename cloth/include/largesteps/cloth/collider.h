#pragma once
// The two small interfaces collision back ends plug in behind, so that the solver needs only
// Eigen: obstacles (rigid bodies, largesteps_cloth_bullet implements it over a Bullet world)
// and the bounding-volume hierarchy of a cloth's own triangles for cloth-cloth contact
// (largesteps_cloth_fcl implements it over an FCL BVHModel). The narrow phase of cloth-cloth
// contact is the solver's own (self_contact.h), so it is the same whatever hierarchy is used.

#include <utility>
#include <vector>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/contact.h"

namespace largesteps::cloth {

// Obstacles moving over the frame. Times are absolute simulated seconds: the owner of the
// obstacles tells the back end where the frame starts, and the back end moves each body along
// its velocity from there, so a query at any time inside the frame sees the body where the
// step sees it.
class ObstacleCollider {
 public:
  virtual ~ObstacleCollider() = default;

  // A cloth of `asset` at `positions` (3n) will be stepped against these obstacles: a back end
  // builds what it keeps per cloth now, at the cloth's set-up, rather than in its first frame.
  // Nothing by default.
  virtual void prepare(const ClothAsset& asset, const Vector& positions) {
    (void)asset, (void)positions;
  }

  // The particles within detectionFactor x thickness of an obstacle at `time` (step start),
  // as contacts, and the cloth edges whose interior is within thickness of an obstacle while
  // both end particles are farther (a box edge between two particles), as obstacle springs.
  // `positions` is 3n. Appends to the lists; must not depend on the thread count.
  virtual void findContacts(const ClothAsset& asset, const Vector& positions, double time,
                            double detectionFactor, std::vector<ObstacleContact>& contacts,
                            std::vector<ContactSpring>& edgeSprings) = 0;

  // After a candidate step from `start` (at `time`) to `end` (at time + stepSize): every
  // particle not flagged in `inContact` that ends within thickness of an obstacle, as a
  // contact whose normal and distance are taken at the step start (the side it came from, so
  // a fast obstacle cannot push it through), with its endDistance and endNormal, and every one
  // whose path over the step went through an obstacle (passedThrough); returns the number of
  // crossings: cloth edges that came to pass through an obstacle's inside or swept over a thin
  // feature, and triangles that passed over an obstacle's corner.
  virtual int checkStep(const ClothAsset& asset, const Vector& start, const Vector& end,
                        double time, double stepSize, const std::vector<char>& inContact,
                        std::vector<ObstacleContact>& entering) = 0;

  // Particles inside an obstacle's shape itself (deeper than the thickness) at `time`.
  virtual int countPenetrations(const Vector& positions, double time) = 0;

  // The cloth's impulse on an obstacle (N s) at a world point, gathered until the owner applies
  // them to the dynamic bodies that are coupled.
  virtual void addImpulse(int obstacle, const Vector3& point, const Vector3& impulse) = 0;

  // How the cloth's impulse on a body would have changed had the body moved otherwise over the
  // step (body_response.h): had its velocity field differed by w(x), the impulse at `point`
  // would have been smaller by block w(other) (N s per m/s). Gathered with the impulses of the
  // step, for a back end that updates its bodies implicitly; ignored by default.
  virtual void addResponse(int obstacle, const Vector3& point, const Vector3& other,
                           const Matrix3& block) {
    (void)obstacle, (void)point, (void)other, (void)block;
  }

  // An accepted step ended at `time`: the impulses added since the last call act on the bodies
  // now, for the rest of the frame (a back end with dynamic bodies changes their velocities, so
  // the cloth's next steps see the body respond; none by default).
  virtual void endStep(double time) { (void)time; }

  // After endStep: the strain limiter moved the cloth's contacts on a body the cloth pushes
  // into it by `displacement` (m, world) over the last step of `stepSize` s; the body goes with
  // them, in position now and in velocity from now on. Ignored by default.
  virtual void moveBody(int obstacle, const Vector3& displacement, double stepSize) {
    (void)obstacle, (void)displacement, (void)stepSize;
  }
  // Whether moveBody moves the bodies; if not, the strain limiter holds their contacts still
  // along the normal, as it does on a body the cloth does not push.
  virtual bool movesBodies() const { return false; }
};

// Candidate pairs of triangles for cloth-cloth contact from a hierarchy over the cloth's
// triangles, refitted (never rebuilt) to the positions it is given.
class TriangleHierarchy {
 public:
  virtual ~TriangleHierarchy() = default;

  // Pairs (a < b) of triangles sharing no particle whose boxes, enlarged by `margin` (m), overlap
  // at `positions`.
  virtual void proximityPairs(const Vector& positions, double margin,
                              std::vector<std::pair<Index, Index>>& pairs) = 0;
  // The same over the motion from `start` to `end`: boxes enclose both (swept volumes).
  virtual void sweptPairs(const Vector& start, const Vector& end, double margin,
                          std::vector<std::pair<Index, Index>>& pairs) = 0;
};

}  // namespace largesteps::cloth
