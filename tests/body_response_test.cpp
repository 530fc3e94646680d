// The cloth's response to the bodies it pushes (body_response.h): what addBodyResponse gives a
// back end is the quadratic form of the step's matrix over the contacts' held directions, body
// by body, plus each sliding contact's friction damper and each obstacle spring's h c + h^2 k
// along its normal; and the springs on pushed bodies hand out bounded impulses on small steps.

#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <memory>
#include <vector>

#include "largesteps/cloth/body_response.h"
#include "largesteps/cloth/contact_response.h"

namespace {

using namespace largesteps::cloth;

// Records the response blocks and evaluates them for a rigid motion of one body.
class RecordingObstacles final : public ObstacleCollider {
 public:
  struct Call {
    Vector3 point, other;
    Matrix3 block;
  };
  std::map<int, std::vector<Call>> calls;

  void findContacts(const ClothAsset&, const Vector&, double, double,
                    std::vector<ObstacleContact>&, std::vector<ContactSpring>&) override {}
  int checkStep(const ClothAsset&, const Vector&, const Vector&, double, double,
                const std::vector<char>&, std::vector<ObstacleContact>&) override {
    return 0;
  }
  int countPenetrations(const Vector&, double) override { return 0; }
  void addImpulse(int, const Vector3&, const Vector3&) override {}
  void addResponse(int obstacle, const Vector3& point, const Vector3& other,
                   const Matrix3& block) override {
    calls[obstacle].push_back({point, other, block});
  }

  // sum over the calls of w(point)^T block w(other), w(x) = linear + angular x (x - centre).
  double form(int obstacle, const Vector3& linear, const Vector3& angular,
              const Vector3& centre) const {
    const auto field = [&](const Vector3& x) { return Vector3(linear + angular.cross(x - centre)); };
    double sum = 0.0;
    const auto found = calls.find(obstacle);
    if (found == calls.end()) return 0.0;
    for (const Call& call : found->second) sum += field(call.point).dot(call.block * field(call.other));
    return sum;
  }
};

Matrix3 someBlock(double seed) {
  Matrix3 block;
  block << 2.0 + seed, 0.3, -0.1 * seed, 0.3, 1.5, 0.2, -0.1 * seed, 0.2, 1.0 + 0.5 * seed;
  return block;
}

ObstacleContact contactOn(int obstacle, Index particle, const Vector3& point,
                          const Vector3& normal, bool pushes) {
  ObstacleContact contact;
  contact.particle = particle;
  contact.obstacle = obstacle;
  contact.point = point;
  contact.normal = normal.normalized();
  contact.pushesObstacle = pushes;
  return contact;
}

}  // namespace

TEST_CASE("the response a pushed body gets is the step's matrix over its own contacts' held "
          "directions, and its springs'",
          "[contact][coupling]") {
  // Four particles in a ring. Particles 0 and 1 lie on body 0 (0 sticks, 1 slides), 2 on body 1,
  // and 3 on body 0 without pushing it (a static or uncoupled body): it must count for nothing,
  // and neither must the blocks between particles on different bodies.
  const auto pattern = std::make_shared<const BlockSparsityPattern>(
      BlockSparsityPattern::fromPairs(4, {{0, 1}, {1, 2}, {2, 3}, {0, 3}}));
  BlockSparseMatrix matrix(pattern);
  for (Index row = 0; row < 4; ++row) {
    for (Index slot = pattern->rowStart[row]; slot < pattern->rowStart[row + 1]; ++slot) {
      const Index column = pattern->columns[slot];
      // Symmetric: (i, j) and (j, i) are transposes.
      const Matrix3 block = row <= column ? someBlock(double(row + 2 * column))
                                          : Matrix3(someBlock(double(column + 2 * row)).transpose());
      matrix.block(slot) = block;
    }
  }
  const std::vector<ObstacleContact> contacts = {
      contactOn(0, 0, Vector3(0.1, 1.0, 0.0), Vector3(0.0, -1.0, 0.0), true),
      contactOn(0, 1, Vector3(-0.1, 1.0, 0.05), Vector3(0.2, -1.0, 0.1), true),
      contactOn(1, 2, Vector3(2.0, 0.5, 0.0), Vector3(1.0, 0.0, 0.0), true),
      contactOn(0, 3, Vector3(0.0, 1.0, -0.1), Vector3(0.0, -1.0, 0.0), false)};
  const std::vector<char> sticking = {1, 0, 0, 0};
  ContactSpring spring;
  spring.count = 2;
  spring.particles = {1, 2, 0, 0};
  spring.weights = {0.5, 0.5, 0.0, 0.0};
  spring.normal = Vector3(0.0, -1.0, 0.0);
  spring.obstacle = 0;
  spring.pushesObstacle = true;
  spring.stiff = true;
  spring.rest = 0.01;
  const std::vector<ContactSpring> springs = {spring};
  const std::vector<Vector3> springPoints = {Vector3(0.05, 0.99, 0.2)};
  const ContactSettings settings;
  const std::vector<double> masses = {0.01, 0.02, 0.01, 0.03};
  const double h = 0.01;

  RecordingObstacles obstacles;
  std::vector<int> contactOf(4, -1);
  std::vector<FrictionTerm> friction(4);
  friction[1].damping << 0.4, 0.0, 0.1, 0.0, 0.0, 0.0, 0.1, 0.0, 0.3;  // N s/m, sliding
  friction[3].damping = Matrix3::Identity();  // on a body it does not push: nothing
  addBodyResponse({matrix, contacts, sticking, friction, springs, springPoints, settings, masses,
                   h},
                  contactOf, obstacles);
  CHECK(contactOf == std::vector<int>(4, -1));  // the scratch is given back clean
  REQUIRE(obstacles.calls.count(0) == 1);
  REQUIRE(obstacles.calls.count(1) == 1);

  const Vector3 centre(0.0, 1.1, 0.0);
  for (const auto& [linear, angular] :
       {std::pair{Vector3(0.3, -1.0, 0.2), Vector3::Zero().eval()},
        std::pair{Vector3(0.0, 0.0, 0.0), Vector3(0.5, -0.2, 1.0)},
        std::pair{Vector3(-0.4, 0.7, 0.1), Vector3(-1.0, 0.3, 0.4)}}) {
    const auto field = [&](const Vector3& x) { return Vector3(linear + angular.cross(x - centre)); };
    // Body 0: particles 0 (all three directions) and 1 (its normal) move with it.
    const Vector3 n1 = contacts[1].normal;
    const Vector3 v0 = field(contacts[0].point);
    const Vector3 v1 = n1 * n1.dot(field(contacts[1].point));
    const double cloth = v0.dot(matrix.blockAt(0, 0) * v0) + v0.dot(matrix.blockAt(0, 1) * v1) +
                         v1.dot(matrix.blockAt(1, 0) * v0) + v1.dot(matrix.blockAt(1, 1) * v1);
    const double along = spring.normal.dot(field(springPoints[0]));
    const double springPart =
        springResponse(spring, settings, h, masses) * along * along;
    // Particle 1 slides: its friction damper h D on the body's velocity there.
    const Vector3 w1 = field(contacts[1].point);
    const double frictionPart = h * w1.dot(friction[1].damping * w1);
    CHECK(obstacles.form(0, linear, angular, centre) ==
          Approx(cloth + springPart + frictionPart).epsilon(1e-12));
    // Body 1: particle 2 along its normal alone.
    const Vector3 n2 = contacts[2].normal;
    const Vector3 v2 = n2 * n2.dot(field(contacts[2].point));
    CHECK(obstacles.form(1, linear, angular, centre) ==
          Approx(v2.dot(matrix.blockAt(2, 2) * v2)).epsilon(1e-12));
  }
  // The spring's part is the h c + h^2 k of contact_response.h: strong damping 10 m / h and an
  // obstacle spring's stiffness 10 m / h^2 (no load yet) on its effective mass (1 / (0.5^2 /
  // 0.02 + 0.5^2 / 0.01) kg).
  const double effective = 1.0 / (0.25 / 0.02 + 0.25 / 0.01);
  CHECK(springResponse(spring, settings, h, masses) ==
        Approx((settings.springDamping + settings.edgeSpringStiffness) * effective));
}

TEST_CASE("a spring on a pushed body closes its shortfall at no more than the push speed, so "
          "its impulse stays bounded on small steps",
          "[contact][coupling]") {
  // An obstacle spring touching its body (gap 0, rest 1 cm) between two particles at rest.
  ContactSpring spring;
  spring.count = 2;
  spring.particles = {0, 1, 0, 0};
  spring.weights = {0.5, 0.5, 0.0, 0.0};
  spring.normal = Vector3(0.0, 1.0, 0.0);
  spring.obstacle = 0;
  spring.stiff = true;
  spring.gap = 0.0;
  spring.rest = 0.01;
  const ContactSettings settings;
  const std::vector<double> masses = {1e-4, 1e-4};  // kg
  const Vector still = Vector::Zero(6);
  const double effective = 1.0 / (0.25 / 1e-4 + 0.25 / 1e-4);  // kg
  for (const double h : {1.0 / 30.0, 1.0 / 30720.0}) {
    CAPTURE(h);
    ContactSpring pushing = spring;
    pushing.pushesObstacle = true;
    // Impulse over the step (N s) with nothing moved: k times the offset the step works on.
    const double held = h * springForceAtEnd(spring, settings, h, masses, still, still, still);
    const double pushed = h * springForceAtEnd(pushing, settings, h, masses, still, still, still);
    const double k = settings.edgeSpringStiffness * effective / (h * h);
    CHECK(held == Approx(h * k * spring.rest));
    CHECK(pushed == Approx(h * k * std::min(spring.rest, settings.maxPushSpeed * h)));
    // The step's right-hand side asks the same of each particle (w h scalar n).
    BlockSparseMatrix matrix(std::make_shared<const BlockSparsityPattern>(
        BlockSparsityPattern::fromPairs(2, {{0, 1}})));
    Vector rightHandSide = Vector::Zero(6);
    addContactSprings({pushing}, settings, h, masses, still, still, matrix, rightHandSide);
    CHECK(rightHandSide(1) == Approx(0.5 * pushed));
    CHECK(rightHandSide(4) == Approx(0.5 * pushed));
  }
  // On the whole step the cap is far (10 cm) and both agree; on the smallest step the still
  // body's spring hands out 1/h times more, the pushed body's the same 3 m/s worth.
  const double smallest = 1.0 / 30720.0;
  ContactSpring pushing = spring;
  pushing.pushesObstacle = true;
  CHECK(smallest * springForceAtEnd(pushing, settings, smallest, masses, still, still, still) ==
        Approx(settings.edgeSpringStiffness * effective * settings.maxPushSpeed));
}
