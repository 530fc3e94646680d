// The contact pipeline of the solver itself (contact_stage.h), against an analytic plane
// obstacle written here, so these tests need no collision back end: the paper's contact
// constraints hold exactly, contacts release when they pull, friction obeys the Coulomb bound,
// and the impulses handed back to the obstacle carry the cloth's weight.

#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <memory>

#include "largesteps/cloth/cloth.h"

namespace {

using namespace largesteps::cloth;

// The half-space n . x < offset + speed t is solid: a floor, a slope or a rising platform.
class PlaneObstacle final : public ObstacleCollider {
 public:
  Vector3 normal = Vector3::UnitY();
  double offset = 0.0;     // m, at time 0
  double speed = 0.0;      // m/s along the normal
  double thickness = 0.01; // m
  double friction = 0.5;
  Vector3 impulse = Vector3::Zero();  // gathered, N s

  double surfaceAt(double time) const { return offset + speed * time; }
  double distance(const Vector3& x, double time) const { return normal.dot(x) - surfaceAt(time); }

  ObstacleContact contactFor(Index p, const Vector3& x, double time) const {
    ObstacleContact contact;
    contact.particle = p;
    contact.normal = normal;
    contact.distance = distance(x, time);
    contact.point = x - contact.distance * normal;
    contact.surfaceVelocity = speed * normal;
    contact.thickness = thickness;
    contact.friction = friction;
    contact.obstacle = 0;
    return contact;
  }
  void findContacts(const ClothAsset& asset, const Vector& positions, double time,
                    double detectionFactor, std::vector<ObstacleContact>& contacts,
                    std::vector<ContactSpring>&) override {
    for (Index p = 0; p < asset.particleCount(); ++p) {
      if (distance(particle(positions, p), time) < detectionFactor * thickness)
        contacts.push_back(contactFor(p, particle(positions, p), time));
    }
  }
  int checkStep(const ClothAsset& asset, const Vector& start, const Vector& end, double time,
                double stepSize, const std::vector<char>& inContact,
                std::vector<ObstacleContact>& entering) override {
    for (Index p = 0; p < asset.particleCount(); ++p) {
      if (!inContact[p] && distance(particle(end, p), time + stepSize) < thickness)
        entering.push_back(contactFor(p, particle(start, p), time));
    }
    return 0;
  }
  int countPenetrations(const Vector& positions, double time) override {
    int count = 0;
    for (Index p = 0; p < static_cast<Index>(positions.size() / 3); ++p)
      count += distance(particle(positions, p), time) < -1e-6 ? 1 : 0;
    return count;
  }
  void addImpulse(int, const Vector3&, const Vector3& value) override { impulse += value; }
};

std::unique_ptr<Cloth> sheetAbove(int resolution, double size, double height, Vector3 normal,
                                  double friction, PlaneObstacle& plane) {
  // A flat sheet lying in the plane n . x = height, centred on the normal's line.
  const Vector3 u = normal.unitOrthogonal();
  const Vector3 v = normal.cross(u);
  TriangleMesh mesh = makeGridSheet(resolution, size, size, Vector3::Zero(), Vector3::UnitZ());
  for (Vector3& x : mesh.positions) {
    const double a = x.x() - 0.5 * size, b = x.z() - 0.5 * size;
    x = a * u + b * v + height * normal;
  }
  ClothSettings settings;
  settings.threads = 1;
  plane.normal = normal;
  plane.friction = friction;
  auto cloth = std::make_unique<Cloth>(ClothAsset::fromMesh(mesh), settings);
  cloth->setObstacles(&plane);
  return cloth;
}

double lowestDistance(const Cloth& cloth, const PlaneObstacle& plane) {
  double lowest = 1e9;
  for (Index p = 0; p < cloth.asset().particleCount(); ++p)
    lowest = std::min(lowest, plane.distance(particle(cloth.state().positions, p), cloth.state().time));
  return lowest;
}

Vector3 centre(const Cloth& cloth) {
  Vector3 sum = Vector3::Zero();
  for (Index p = 0; p < cloth.asset().particleCount(); ++p) sum += particle(cloth.state().positions, p);
  return sum / cloth.asset().particleCount();
}

double totalMass(const Cloth& cloth) {
  double mass = 0.0;
  for (double m : cloth.masses()) mass += m;
  return mass;
}

}  // namespace

TEST_CASE("a sheet dropped on a floor lands on it, never inside, and comes to rest",
          "[contact]") {
  PlaneObstacle floor;
  auto cloth = sheetAbove(16, 0.5, 0.3, Vector3::UnitY(), 0.5, floor);
  double lowest = 1e9;
  int framesWithContact = 0;
  for (int frame = 0; frame < 90; ++frame) {
    const FrameProfile profile = cloth->advance(1.0 / 30.0);
    REQUIRE(!profile.failed);
    REQUIRE(cloth->state().positions.allFinite());
    REQUIRE(profile.penetrations == 0);
    lowest = std::min(lowest, lowestDistance(*cloth, floor));
    framesWithContact += profile.contacts > 0 ? 1 : 0;
  }
  CHECK(lowest > 0.0);  // never inside the solid
  CHECK(framesWithContact > 50);
  // At rest on the floor, held at the thickness.
  double largestSpeed = 0.0;
  for (Index p = 0; p < cloth->asset().particleCount(); ++p)
    largestSpeed = std::max(largestSpeed, particle(cloth->state().velocities, p).norm());
  CHECK(largestSpeed < 1e-3);
  CHECK(centre(*cloth).y() == Approx(floor.thickness).margin(2e-3));
}

TEST_CASE("contact constraints give each contact the obstacle's normal velocity exactly",
          "[contact]") {
  // A platform rising at 0.5 m/s under a resting sheet carries it: every contact particle
  // moves up at exactly the platform's speed (the paper's z), and none goes inside.
  PlaneObstacle platform;
  auto cloth = sheetAbove(12, 0.4, 0.01, Vector3::UnitY(), 0.5, platform);
  for (int frame = 0; frame < 10; ++frame) cloth->advance(1.0 / 30.0);
  platform.speed = 0.5;
  platform.offset = -0.5 * cloth->state().time;  // continuous: the surface is at 0 now
  for (int frame = 0; frame < 15; ++frame) {
    const FrameProfile profile = cloth->advance(1.0 / 30.0);
    REQUIRE(profile.penetrations == 0);
    REQUIRE(profile.contacts == cloth->asset().particleCount());
    for (Index p = 0; p < cloth->asset().particleCount(); ++p)
      REQUIRE(particle(cloth->state().velocities, p).y() == Approx(0.5).margin(1e-9));
  }
  CHECK(lowestDistance(*cloth, platform) == Approx(platform.thickness).margin(1e-6));
}

TEST_CASE("a contact whose constraint pulls is released", "[contact]") {
  // A sheet resting on the floor, one edge pinned and then lifted: the lifted side leaves the
  // floor. Held by its contact constraints it could not (they keep the normal velocity 0).
  PlaneObstacle floor;
  auto cloth = sheetAbove(12, 0.4, 0.01, Vector3::UnitY(), 0.5, floor);
  for (int frame = 0; frame < 10; ++frame) cloth->advance(1.0 / 30.0);
  const Index n = 12;
  for (Index i = 0; i < n; ++i) {
    ParticleConstraint pin;
    pin.particle = i;  // the v = 0 edge
    pin.anchor = particle(cloth->state().positions, i);
    pin.anchorVelocity = Vector3(0.0, 0.6, 0.0);
    cloth->addConstraint(pin);
  }
  for (int frame = 0; frame < 15; ++frame) REQUIRE(!cloth->advance(1.0 / 30.0).failed);
  // The second row, next to the lifted edge, has left the floor with it.
  double secondRow = 0.0;
  for (Index i = n; i < 2 * n; ++i) secondRow += particle(cloth->state().positions, i).y() / n;
  CHECK(secondRow > 0.15);
  CHECK(lowestDistance(*cloth, floor) > 0.0);
}

TEST_CASE("friction holds a sheet below the friction angle and lets it slide above",
          "[contact][friction]") {
  // Slope 20 degrees: tan = 0.36. With mu = 0.6 the sheet holds (it may creep at the documented
  // rate, far below sliding); with mu = 0.2 it slides, accelerating at about g (sin - mu cos).
  const double slope = 20.0 * M_PI / 180.0;
  const Vector3 normal(-std::sin(slope), std::cos(slope), 0.0);
  const Vector3 downhill = Vector3(-std::cos(slope), -std::sin(slope), 0.0);
  auto travel = [&](double friction) {
    PlaneObstacle plane;
    auto cloth = sheetAbove(10, 0.3, 0.01, normal, 1.0, plane);
    for (int frame = 0; frame < 10; ++frame) cloth->advance(1.0 / 30.0);  // settle, held
    plane.friction = friction;
    const Vector3 before = centre(*cloth);
    for (int frame = 0; frame < 30; ++frame) REQUIRE(!cloth->advance(1.0 / 30.0).failed);
    return (centre(*cloth) - before).dot(downhill);
  };
  const double held = travel(0.6);
  const double sliding = travel(0.2);
  // One second of sliding at g (sin - mu cos) = 1.51 m/s^2 from rest covers 0.75 m.
  const double expected = 0.5 * 9.81 * (std::sin(slope) - 0.2 * std::cos(slope));
  WARN("downhill travel in 1 s: held " << held << " m, sliding " << sliding << " m (Coulomb "
       << expected << " m)");
  CHECK(sliding == Approx(expected).epsilon(0.15));
  CHECK(std::abs(held) < 0.01 * expected);
}

TEST_CASE("the floor receives the sheet's weight as impulses", "[contact][coupling]") {
  PlaneObstacle floor;
  auto cloth = sheetAbove(12, 0.4, 0.01, Vector3::UnitY(), 0.5, floor);
  for (int frame = 0; frame < 20; ++frame) cloth->advance(1.0 / 30.0);
  floor.impulse.setZero();
  const int frames = 30;
  for (int frame = 0; frame < frames; ++frame) cloth->advance(1.0 / 30.0);
  const Vector3 force = floor.impulse / (frames / 30.0);
  const double weight = totalMass(*cloth) * 9.81;
  CHECK(force.y() == Approx(-weight).epsilon(0.02));
  CHECK(std::abs(force.x()) < 1e-3 * weight);
}

namespace {

// Every pair of triangles sharing no particle: the hierarchy's contract with no culling, so the
// layered test below needs no collision back end.
class AllTrianglePairs final : public TriangleHierarchy {
 public:
  explicit AllTrianglePairs(const ClothAsset& asset) {
    for (const TriangleConstants& triangle : asset.triangles())
      triangles_.push_back(triangle.particles);
  }
  void proximityPairs(const Vector&, double, std::vector<std::pair<Index, Index>>& pairs) override {
    allPairs(pairs);
  }
  void sweptPairs(const Vector&, const Vector&, double,
                  std::vector<std::pair<Index, Index>>& pairs) override {
    allPairs(pairs);
  }

 private:
  void allPairs(std::vector<std::pair<Index, Index>>& pairs) const {
    pairs.clear();
    const auto count = static_cast<Index>(triangles_.size());
    for (Index a = 0; a < count; ++a) {
      for (Index b = a + 1; b < count; ++b) {
        bool shared = false;
        for (Index p : triangles_[a])
          for (Index q : triangles_[b])
            shared = shared || p == q;
        if (!shared)
          pairs.emplace_back(a, b);
      }
    }
  }
  std::vector<std::array<Index, 3>> triangles_;
};

}  // namespace

TEST_CASE("a layer lying on another that lies on the floor rests a thickness above it",
          "[contact][self]") {
  // Two 6x6 sheets, one piece each of the same cloth: the lower at the floor's thickness, the
  // upper dropped from 7 mm above it (pairs closer than 1.5 cloth thickness, 6 mm, in the
  // initial shape are never paired). Landing, the upper layer sinks within the floor's
  // detection distance (1.25 x 10 mm) and its particles become floor contacts, but their
  // cloth-cloth springs must lift them to a thickness (4 mm) above the lower layer: the floor's
  // own correction alone put them beside it, the layers coplanar, every step a crossing.
  PlaneObstacle floor;
  const double size = 0.3;
  const double cell = size / 5.0;
  TriangleMesh lower = makeGridSheet(6, size, size, Vector3::Zero(), Vector3::UnitZ());
  TriangleMesh upper = makeGridSheet(6, size, size, Vector3::Zero(), Vector3::UnitZ());
  const auto lowerCount = static_cast<Index>(lower.positions.size());
  for (Vector3& x : lower.positions)
    x.y() = floor.thickness;
  for (Vector3& x : upper.positions)
    x += Vector3(0.5 * cell, floor.thickness + 0.007, 0.5 * cell);  // over triangle interiors
  TriangleMesh both = lower;
  both.positions.insert(both.positions.end(), upper.positions.begin(), upper.positions.end());
  for (auto triangle : upper.triangles) {
    for (Index& p : triangle)
      p += lowerCount;
    both.triangles.push_back(triangle);
  }
  both.restCoordinates.insert(both.restCoordinates.end(), upper.restCoordinates.begin(),
                              upper.restCoordinates.end());
  REQUIRE(validateMesh(both).empty());

  ClothSettings settings;
  settings.threads = 1;
  settings.contact.selfContact = true;
  Cloth cloth(ClothAsset::fromMesh(both), settings);
  cloth.setObstacles(&floor);
  cloth.setTriangleHierarchy(std::make_unique<AllTrianglePairs>(cloth.asset()));
  const double thickness = settings.contact.thickness;

  int crossingRejections = 0;
  FrameProfile last;
  for (int frame = 0; frame < 30; ++frame) {
    last = cloth.advance(1.0 / 30.0);
    REQUIRE(!last.failed);
    REQUIRE(cloth.state().positions.allFinite());
    crossingRejections += last.crossingRejections;
  }
  double upperLowest = 1e9, upperMean = 0.0, lowerHighest = -1e9;
  const Index particles = cloth.asset().particleCount();
  for (Index p = 0; p < particles; ++p) {
    const double y = particle(cloth.state().positions, p).y();
    if (p < lowerCount) {
      lowerHighest = std::max(lowerHighest, y);
    } else {
      upperLowest = std::min(upperLowest, y);
      upperMean += y / static_cast<double>(particles - lowerCount);
    }
  }
  CHECK(lowerHighest == Approx(floor.thickness).margin(1e-3));
  CHECK(upperLowest > lowerHighest + 0.5 * thickness);
  CHECK(upperMean == Approx(floor.thickness + thickness).margin(1e-3));
  // Resting, the pair takes whole frames: no crossings, one step a frame (landing may halve
  // a step or two).
  CHECK(crossingRejections <= 4);
  CHECK(last.crossingRejections == 0);
  CHECK(last.steps == 1);
}

namespace {

// A collider whose check reports what the test scripts: particles that ended in its margin
// and a number of cloth edges through its shape (a thin limb between particles).
class ScriptedObstacle final : public ObstacleCollider {
 public:
  std::vector<ObstacleContact> entering;
  int edgesThrough = 0;
  void findContacts(const ClothAsset&, const Vector&, double, double,
                    std::vector<ObstacleContact>&, std::vector<ContactSpring>&) override {}
  int checkStep(const ClothAsset&, const Vector&, const Vector&, double, double,
                const std::vector<char>&, std::vector<ObstacleContact>& found) override {
    found.insert(found.end(), entering.begin(), entering.end());
    return edgesThrough;
  }
  int countPenetrations(const Vector&, double) override { return 0; }
  void addImpulse(int, const Vector3&, const Vector3&) override {}
  // What prepare was handed (the cloth's set-up for its back end).
  int prepared = 0;
  Index preparedParticles = -1;
  Vector preparedPositions;
  void prepare(const ClothAsset& asset, const Vector& positions) override {
    ++prepared;
    preparedParticles = asset.particleCount();
    preparedPositions = positions;
  }
};

TEST_CASE("a cloth given obstacles lets the back end prepare for it at once, not in a frame",
          "[contact]") {
  // The Bullet back end builds the cloth's particle tree in prepare: 8 ms of a 64x64 drape's
  // first frame otherwise.
  ClothSettings settings;
  settings.threads = 1;
  Cloth cloth(ClothAsset::fromMesh(makeGridSheet(5, 0.3, 0.3, Vector3(0, 1, 0),
                                                 Vector3::UnitZ())),
              settings);
  ScriptedObstacle obstacle;
  cloth.setObstacles(&obstacle);
  CHECK(obstacle.prepared == 1);
  CHECK(obstacle.preparedParticles == cloth.asset().particleCount());
  CHECK(obstacle.preparedPositions == cloth.state().positions);
  cloth.setObstacles(nullptr);
  CHECK(obstacle.prepared == 1);
}

ObstacleContact inMargin(Index particle, double endDistance, const Vector3& endNormal) {
  ObstacleContact contact;
  contact.particle = particle;
  contact.normal = Vector3::UnitY();  // the side it came from
  contact.endNormal = endNormal;
  contact.distance = 0.02;
  contact.endDistance = endDistance;
  contact.thickness = 0.01;
  contact.obstacle = 0;
  return contact;
}

}  // namespace

TEST_CASE("under a tight budget, an edge through an obstacle between particles in its margin "
          "is fixed by lifting them only when one can be lifted",
          "[contact][budget]") {
  // The cheaper fix of a budget that cannot pay for a re-solve (ContactStage::holdInside): an
  // edge through a thin limb between particles just outside it is cleared by lifting those
  // nearer than 0.75 of the thickness, on the side they came from. When none can be lifted,
  // the edge is still through the limb: the check must say Crossing, never let it pass.
  ClothSettings settings;
  settings.threads = 1;
  const Cloth cloth(ClothAsset::fromMesh(makeGridSheet(4, 0.3, 0.3, Vector3::Zero(),
                                                       Vector3::UnitZ())),
                    settings);
  const ForceModel forces = ForceModel::fromMaterial(ClothMaterial{});
  const Vector zero = Vector::Zero(3 * cloth.asset().particleCount());
  const std::vector<ParticleConstraint> none;
  const PcgSettings solver;
  // The asset, forces, masses, external force, constraints, y, solver, threads, contact
  // terms, air and strain bounds of a step.
  const StepInputs inputs{
      cloth.asset(), forces, cloth.masses(), zero, none, zero, solver, 1, nullptr, nullptr,
      StrainBounds{}};
  const ContactSettings contactSettings;
  const ClothState start = cloth.state();
  const auto checked = [&](const ObstacleContact& contact, ClothState& candidate,
                           ContactStage& stage) {
    ScriptedObstacle obstacle;
    obstacle.entering = {contact};
    obstacle.edgesThrough = 1;
    stage.setObstacles(&obstacle);
    stage.detect(inputs, contactSettings, start);
    const ContactStage::Outcome outcome =
        stage.check(inputs, contactSettings, start, candidate, 0.01, 0, true);
    stage.setObstacles(nullptr);
    return outcome;
  };
  const Index p = 5;
  SECTION("a particle 3 mm out, on its side, is lifted to 7.5 mm") {
    ContactStage stage;
    ClothState candidate = start;
    REQUIRE(checked(inMargin(p, 0.003, Vector3::UnitY()), candidate, stage) ==
            ContactStage::Outcome::Inside);
    std::vector<ParticleConstraint> held;
    const Vector3 before = particle(candidate.positions, p);
    CHECK(stage.holdInside(candidate, held) == 1);
    CHECK((particle(candidate.positions, p) - before - Vector3(0.0, 0.0045, 0.0)).norm() < 1e-12);
    REQUIRE(held.size() == 1);
    CHECK(held[0].particle == p);
    CHECK(held[0].kind == ConstraintKind::Plane);
  }
  SECTION("a particle 8 mm out is not lifted, and the edge through is a crossing") {
    ContactStage stage;
    ClothState candidate = start;
    CHECK(checked(inMargin(p, 0.008, Vector3::UnitY()), candidate, stage) ==
          ContactStage::Outcome::Crossing);
  }
  SECTION("a particle past the limb (its end normal against the side it came from) is not "
          "lifted out on the far side") {
    ContactStage stage;
    ClothState candidate = start;
    CHECK(checked(inMargin(p, 0.003, -Vector3::UnitY()), candidate, stage) ==
          ContactStage::Outcome::Crossing);
  }
}
