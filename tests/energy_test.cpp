// Per-element checks of the stretch, shear and bend terms (../shared/docs/method.md section 7):
// forces against finite differences of the energies, Jacobians against finite differences of the
// forces, the positive semidefinite projection against a dense eigen-decomposition, and the
// invariants (no force at rest or under rigid motion, zero net force and torque).
//
// A triangle's terms work on F = [wu wv] (6-vector (wu; wv)); the tests map them to the three
// corners with G = dF/dx (6 x 9, blocks dwu_k I and dwv_k I), as force_model.cpp does:
// corner force = -G^T stress, corner matrix = G^T K_F G.

#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/force_model.h"

using namespace largesteps::cloth;
using largesteps::testing::compareGradient;
using largesteps::testing::compareJacobian;
using largesteps::testing::randomRotation;
using largesteps::testing::relativeDifference;
using largesteps::testing::smallestEigenvalueRatio;
using largesteps::testing::uniform;
using largesteps::testing::uniformVector;

namespace {

using CornerMap = Eigen::Matrix<double, 6, 9>;

struct Triangle {
  std::array<Vector2, 3> rest;
  TriangleConstants constants;
  CornerMap map;  // G
};

// A triangle with random rest (u, v) corners, its constants taken from ClothAsset itself. The
// rest area is kept above 0.01 m^2 so that dwu, dwv stay moderate.
Triangle randomTriangle(std::mt19937& generator) {
  Triangle triangle;
  double doubleArea = 0.0;
  do {
    for (Vector2& corner : triangle.rest) {
      corner = Vector2(uniform(generator, -0.3, 0.3), uniform(generator, -0.3, 0.3));
    }
    const Vector2 side1 = triangle.rest[1] - triangle.rest[0];
    const Vector2 side2 = triangle.rest[2] - triangle.rest[0];
    doubleArea = side1.x() * side2.y() - side2.x() * side1.y();
  } while (std::abs(doubleArea) < 0.02);
  TriangleMesh mesh;
  for (const Vector2& corner : triangle.rest)
    mesh.positions.emplace_back(corner.x(), corner.y(), 0.0);
  mesh.triangles.push_back({0, 1, 2});
  mesh.restCoordinates.push_back(triangle.rest);
  triangle.constants = ClothAsset::fromMesh(mesh)->triangles().front();
  triangle.map.setZero();
  for (int k = 0; k < 3; ++k) {
    triangle.map.block<3, 3>(0, 3 * k) = triangle.constants.dwu[k] * Matrix3::Identity();
    triangle.map.block<3, 3>(3, 3 * k) = triangle.constants.dwv[k] * Matrix3::Identity();
  }
  return triangle;
}

// Deformed states: corners x_k = R L (u_k, v_k) + t + noise with L = [[su, shear], [0, sv], [0,
// 0]].
struct StrainCase {
  const char* name;
  double scaleU, scaleV, shear;
};
constexpr StrainCase kStrainCases[] = {
    {"compressed", 0.7, 0.8, 0.15}, {"stretched", 1.3, 1.2, -0.2}, {"mixed", 0.85, 1.25, 0.3}};

Vector deformedCorners(const Triangle& triangle, const StrainCase& strain, double noise,
                       std::mt19937& generator) {
  const Matrix3 rotation = randomRotation(generator);
  Eigen::Matrix<double, 3, 2> linear;
  linear << strain.scaleU, strain.shear, 0.0, strain.scaleV, 0.0, 0.0;
  const Vector3 offset = uniformVector(generator, 3, -1.0, 1.0);
  Vector corners(9);
  for (int k = 0; k < 3; ++k) {
    corners.segment<3>(3 * k) = rotation * (linear * triangle.rest[k]) + offset +
                                noise * uniformVector(generator, 3, -1.0, 1.0);
  }
  return corners;
}

// A stretch or shear term with the closed form of the damping Jacobian term the paper drops,
// kd a dC/dx (dCdot/dx)^T (summed over conditions), which -df/dx holds beyond the kept stiffness.
struct MembraneTerm {
  std::string name;
  std::function<MembraneResponse(const TriangleDeformation&, double, HessianMode)> evaluate;
  std::function<Matrix9(const Triangle&, const TriangleDeformation&)> droppedTerm;
};

Matrix9 stretchDroppedTerm(const StretchEnergy& stretch, const Triangle& triangle,
                           const TriangleDeformation& deformation) {
  Matrix9 dropped = Matrix9::Zero();
  const Vector3* directions[2][2] = {{&deformation.wu, &deformation.wuRate},
                                     {&deformation.wv, &deformation.wvRate}};
  for (int axis = 0; axis < 2; ++axis) {
    const Vector3& w = *directions[axis][0];
    const Vector3& rate = *directions[axis][1];
    const Vector3 unit = w.normalized();
    const Vector3 rateAcross = (Matrix3::Identity() - unit * unit.transpose()) * rate / w.norm();
    Vector9 conditionGradient, rateGradient;  // dC/dx_k = dw_k w^, dCdot/dx_k = dw_k rateAcross
    for (int k = 0; k < 3; ++k) {
      const double dw = axis == 0 ? triangle.constants.dwu[k] : triangle.constants.dwv[k];
      conditionGradient.segment<3>(3 * k) = dw * unit;
      rateGradient.segment<3>(3 * k) = dw * rateAcross;
    }
    dropped += stretch.dampingCoefficient * triangle.constants.restArea * conditionGradient *
               rateGradient.transpose();
  }
  return dropped;
}

Matrix9 shearDroppedTerm(const ShearEnergy& shear, const Triangle& triangle,
                         const TriangleDeformation& deformation) {
  Vector9 conditionGradient, rateGradient;
  for (int k = 0; k < 3; ++k) {
    const double du = triangle.constants.dwu[k], dv = triangle.constants.dwv[k];
    conditionGradient.segment<3>(3 * k) = du * deformation.wv + dv * deformation.wu;
    rateGradient.segment<3>(3 * k) = du * deformation.wvRate + dv * deformation.wuRate;
  }
  return shear.dampingCoefficient * triangle.constants.restArea * conditionGradient *
         rateGradient.transpose();
}

// The calibrated stiffnesses of method.md section 9, damping as a time constant in seconds.
std::vector<MembraneTerm> membraneTerms(double dampingRatio) {
  std::vector<MembraneTerm> terms;
  for (const auto& [name, restU, restV] :
       {std::tuple{"stretch", 1.0, 1.0}, std::tuple{"anisotropic stretch", 0.9, 1.1}}) {
    const StretchEnergy stretch{5000.0, dampingRatio * 5000.0, restU, restV};
    terms.push_back({name,
                     [stretch](const TriangleDeformation& d, double a, HessianMode m) {
                       return stretch.evaluate(d, a, m);
                     },
                     [stretch](const Triangle& t, const TriangleDeformation& d) {
                       return stretchDroppedTerm(stretch, t, d);
                     }});
  }
  const ShearEnergy shear{500.0, dampingRatio * 500.0};
  terms.push_back({"shear",
                   [shear](const TriangleDeformation& d, double a, HessianMode m) {
                     return shear.evaluate(d, a, m);
                   },
                   [shear](const Triangle& t, const TriangleDeformation& d) {
                     return shearDroppedTerm(shear, t, d);
                   }});
  return terms;
}

// PSD part by dense eigen-decomposition: negative eigenvalues set to zero.
Matrix6 densePositivePart(const Matrix6& symmetric) {
  const Eigen::SelfAdjointEigenSolver<Matrix6> eigen(symmetric);
  const Vector6 clamped = eigen.eigenvalues().cwiseMax(0.0);
  return eigen.eigenvectors() * clamped.asDiagonal() * eigen.eigenvectors().transpose();
}

Vector9 cornerForce(const Triangle& triangle, const MembraneResponse& response) {
  return -triangle.map.transpose() * (response.elasticStress + response.dampingStress);
}

// Net force and net torque about the origin of a set of corner forces, relative to the largest
// corner force (times the largest lever arm for the torque).
std::pair<double, double> netForceAndTorque(const Vector& positions, const Vector& forces) {
  Vector3 force = Vector3::Zero(), torque = Vector3::Zero();
  double largestForce = 0.0, largestArm = 0.0;
  for (Eigen::Index k = 0; k < positions.size() / 3; ++k) {
    force += forces.segment<3>(3 * k);
    torque += positions.segment<3>(3 * k).cross(forces.segment<3>(3 * k));
    largestForce = std::max(largestForce, forces.segment<3>(3 * k).norm());
    largestArm = std::max(largestArm, positions.segment<3>(3 * k).norm());
  }
  return {force.norm() / largestForce, torque.norm() / (largestForce * largestArm)};
}

}  // namespace

TEST_CASE("triangle constants give F = [dx1 dx2] times the inverse rest matrix", "[energy]") {
  std::mt19937 generator(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Triangle triangle = randomTriangle(generator);
    const Vector corners = uniformVector(generator, 9, -1.0, 1.0);
    Eigen::Matrix<double, 3, 2> sides;
    sides << corners.segment<3>(3) - corners.segment<3>(0),
        corners.segment<3>(6) - corners.segment<3>(0);
    Eigen::Matrix2d restSides;
    restSides << triangle.rest[1] - triangle.rest[0], triangle.rest[2] - triangle.rest[0];
    const Eigen::Matrix<double, 3, 2> expected = sides * restSides.inverse();
    const TriangleDeformation deformation =
        triangleDeformation(triangle.constants, corners, Vector::Zero(9));
    CHECK(relativeDifference(deformation.wu, expected.col(0)) < 1e-12);
    CHECK(relativeDifference(deformation.wv, expected.col(1)) < 1e-12);
    CHECK(triangle.constants.restArea == Approx(0.5 * std::abs(restSides.determinant())));
  }
}

TEST_CASE("stretch and shear forces are minus the energy gradient", "[energy][membrane]") {
  for (const double dampingRatio : {0.0, 0.05}) {
    for (const MembraneTerm& term : membraneTerms(dampingRatio)) {
      for (unsigned seed = 1; seed <= 4; ++seed) {
        for (const StrainCase& strain : kStrainCases) {
          std::mt19937 generator(seed);
          const Triangle triangle = randomTriangle(generator);
          const Vector positions = deformedCorners(triangle, strain, 0.01, generator);
          const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
          const double area = triangle.constants.restArea;
          auto energy = [&](const Eigen::VectorXd& x) {
            return term
                .evaluate(triangleDeformation(triangle.constants, x, velocities), area,
                          HessianMode::Exact)
                .energy;
          };
          const MembraneResponse response =
              term.evaluate(triangleDeformation(triangle.constants, positions, velocities), area,
                            HessianMode::Exact);
          INFO(term.name << ", " << strain.name << ", seed " << seed << ", damping ratio "
                         << dampingRatio);
          // The states are what they are named: compressed (|w| < 1 on both axes), stretched
          // (|w| > 1 on both) or mixed.
          const TriangleDeformation deformation =
              triangleDeformation(triangle.constants, positions, velocities);
          const double lengthU = deformation.wu.norm(), lengthV = deformation.wv.norm();
          CAPTURE(lengthU, lengthV);
          if (strain.name == std::string("compressed"))
            CHECK((lengthU < 1.0 && lengthV < 1.0));
          if (strain.name == std::string("stretched"))
            CHECK((lengthU > 1.0 && lengthV > 1.0));
          // dE/dx = G^T elasticStress (the elastic force is its negative), with or without damping.
          CHECK_JACOBIAN_CLOSE(
              compareGradient(energy, positions, triangle.map.transpose() * response.elasticStress),
              1e-6);
          if (dampingRatio == 0.0)
            CHECK(response.dampingStress.isZero(0.0));
        }
      }
    }
  }
}

TEST_CASE("exact membrane stiffness is minus the force Jacobian less the dropped damping term",
          "[energy][membrane]") {
  for (const double dampingRatio : {0.0, 0.05}) {
    for (const MembraneTerm& term : membraneTerms(dampingRatio)) {
      for (unsigned seed = 1; seed <= 4; ++seed) {
        for (const StrainCase& strain : kStrainCases) {
          std::mt19937 generator(100 + seed);
          const Triangle triangle = randomTriangle(generator);
          const Vector positions = deformedCorners(triangle, strain, 0.01, generator);
          const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
          const double area = triangle.constants.restArea;
          auto minusForce = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
            return -cornerForce(
                triangle, term.evaluate(triangleDeformation(triangle.constants, x, velocities),
                                        area, HessianMode::Exact));
          };
          auto minusForceOfVelocity = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
            return -cornerForce(
                triangle, term.evaluate(triangleDeformation(triangle.constants, positions, v), area,
                                        HessianMode::Exact));
          };
          const TriangleDeformation deformation =
              triangleDeformation(triangle.constants, positions, velocities);
          const MembraneResponse response = term.evaluate(deformation, area, HessianMode::Exact);
          const Matrix9 stiffness = triangle.map.transpose() * response.stiffness * triangle.map;
          const Matrix9 damping = triangle.map.transpose() * response.damping * triangle.map;
          INFO(term.name << ", " << strain.name << ", seed " << seed << ", damping ratio "
                         << dampingRatio);
          // -df/dx = G^T K_F G + kd a dC/dx (dCdot/dx)^T.
          CHECK_JACOBIAN_CLOSE(compareJacobian(minusForce, positions,
                                               stiffness + term.droppedTerm(triangle, deformation)),
                               1e-6);
          // -df/dv = G^T D_F G (the damping force is linear in v).
          CHECK_JACOBIAN_CLOSE(compareJacobian(minusForceOfVelocity, velocities, damping), 1e-6);
        }
      }
    }
  }
}

TEST_CASE("projected membrane stiffness is the positive semidefinite part of the exact one",
          "[energy][membrane][projection]") {
  for (const MembraneTerm& term : membraneTerms(0.05)) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      for (const StrainCase& strain : kStrainCases) {
        std::mt19937 generator(200 + seed);
        const Triangle triangle = randomTriangle(generator);
        const Vector positions = deformedCorners(triangle, strain, 0.01, generator);
        const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
        const TriangleDeformation deformation =
            triangleDeformation(triangle.constants, positions, velocities);
        const double area = triangle.constants.restArea;
        const MembraneResponse exact = term.evaluate(deformation, area, HessianMode::Exact);
        const MembraneResponse projected =
            term.evaluate(deformation, area, HessianMode::PositiveSemidefinite);
        const Matrix9 corner = triangle.map.transpose() * projected.stiffness * triangle.map;
        INFO(term.name << ", " << strain.name << ", seed " << seed);
        CHECK(relativeDifference(exact.stiffness, exact.stiffness.transpose()) < 1e-14);
        CHECK(relativeDifference(projected.stiffness, projected.stiffness.transpose()) < 1e-14);
        CHECK(relativeDifference(corner, corner.transpose()) < 1e-14);
        CHECK(smallestEigenvalueRatio(projected.stiffness) >= -1e-9);
        CHECK(smallestEigenvalueRatio(corner) >= -1e-9);
        CHECK(relativeDifference(projected.stiffness, densePositivePart(exact.stiffness)) < 1e-9);
        // The projection touches the stiffness only.
        CHECK(projected.energy == exact.energy);
        CHECK(projected.elasticStress == exact.elasticStress);
        CHECK(projected.damping == exact.damping);
        // Every case is sheared (sigma != 0), so the exact shear matrix is indefinite there and
        // the projection had work to do.
        if (term.name == "shear")
          CHECK(smallestEigenvalueRatio(exact.stiffness) < -1e-6);
      }
    }
  }
}

TEST_CASE("compression makes the exact stretch stiffness indefinite",
          "[energy][membrane][projection]") {
  std::mt19937 generator(5);
  const Triangle triangle = randomTriangle(generator);
  const Vector positions = deformedCorners(triangle, kStrainCases[0], 0.0, generator);
  const TriangleDeformation deformation =
      triangleDeformation(triangle.constants, positions, Vector::Zero(9));
  REQUIRE(deformation.wu.norm() < 1.0);
  REQUIRE(deformation.wv.norm() < 1.0);
  const StretchEnergy stretch{5000.0, 250.0};
  const Matrix6 exact =
      stretch.evaluate(deformation, triangle.constants.restArea, HessianMode::Exact).stiffness;
  const Matrix6 projected =
      stretch.evaluate(deformation, triangle.constants.restArea, HessianMode::PositiveSemidefinite)
          .stiffness;
  CHECK(smallestEigenvalueRatio(exact) < -1e-3);
  CHECK(smallestEigenvalueRatio(projected) >= -1e-9);
  CHECK(relativeDifference(projected, densePositivePart(exact)) < 1e-9);
}

TEST_CASE("projection keeps an exact membrane stiffness that is already positive semidefinite",
          "[energy][membrane][projection]") {
  std::mt19937 generator(7);
  const Triangle triangle = randomTriangle(generator);
  // Stretched, unsheared, at rest: stretch has k C >= 0 across, shear has C = 0.
  const Vector positions =
      deformedCorners(triangle, {"stretched unsheared", 1.2, 1.1, 0.0}, 0.0, generator);
  const TriangleDeformation deformation =
      triangleDeformation(triangle.constants, positions, Vector::Zero(9));
  for (const MembraneTerm& term : membraneTerms(0.05)) {
    INFO(term.name);
    const Matrix6 exact =
        term.evaluate(deformation, triangle.constants.restArea, HessianMode::Exact).stiffness;
    const Matrix6 projected =
        term.evaluate(deformation, triangle.constants.restArea, HessianMode::PositiveSemidefinite)
            .stiffness;
    CHECK(smallestEigenvalueRatio(exact) >= -1e-12);
    CHECK(relativeDifference(projected, exact) < 1e-12);
  }
}

TEST_CASE("shear projection handles its degenerate eigenbases", "[energy][membrane][projection]") {
  // g = (wv; wu) lies wholly in one eigenspace of J when wu = +-wv; the condition rate alone
  // makes sigma nonzero when wu is perpendicular to wv but moving.
  std::mt19937 generator(3);
  const Vector3 a = uniformVector(generator, 3, -1.0, 1.0);
  const Vector3 b = a.cross(Vector3(uniformVector(generator, 3, -1.0, 1.0)));
  const Vector3 rate1 = uniformVector(generator, 3, -1.0, 1.0);
  const Vector3 rate2 = uniformVector(generator, 3, -1.0, 1.0);
  const std::pair<const char*, TriangleDeformation> cases[] = {
      {"wu = wv", {a, a, rate1, rate2}},
      {"wu = -wv", {a, -a, rate1, rate2}},
      {"wu = wv, at rest", {a, a, Vector3::Zero(), Vector3::Zero()}},
      {"wu perpendicular to wv, moving", {a, b, rate1, rate2}},
      {"wu perpendicular to wv, at rest", {a, b, Vector3::Zero(), Vector3::Zero()}},
      {"collapsed", {Vector3::Zero(), Vector3::Zero(), rate1, rate2}}};
  const ShearEnergy shear{500.0, 25.0};
  for (const auto& [name, deformation] : cases) {
    INFO(name);
    const Matrix6 exact = shear.evaluate(deformation, 0.02, HessianMode::Exact).stiffness;
    const Matrix6 projected =
        shear.evaluate(deformation, 0.02, HessianMode::PositiveSemidefinite).stiffness;
    CHECK(projected.allFinite());
    CHECK(relativeDifference(projected, densePositivePart(exact)) < 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// Bending stencils (stencil layout in cloth_asset.h: edge x0-x1, wing tips x2 and x3).

namespace {

struct StencilShape {
  double edgeLength, tipA, heightA, tipB, heightB;
};

StencilShape randomShape(std::mt19937& generator) {
  const double length = uniform(generator, 0.5, 1.5);
  return {length, uniform(generator, -0.3, 1.3) * length, uniform(generator, 0.3, 1.0),
          uniform(generator, -0.3, 1.3) * length, uniform(generator, 0.3, 1.0)};
}

// The edge runs from the origin along +x; flat, wing A lies at y > 0 and wing B at y < 0, both
// normals +z. Each wing is then turned about the edge (the x axis) by its fold angle. The code's
// convention, measured here: bendAngle = foldB - foldA, so lifting wing A towards its normal
// gives a negative angle.
Vector12 foldedStencil(const StencilShape& shape, double foldA, double foldB) {
  Vector12 positions;
  positions << 0.0, 0.0, 0.0, shape.edgeLength, 0.0, 0.0, shape.tipA,
      shape.heightA * std::cos(foldA), shape.heightA * std::sin(foldA), shape.tipB,
      -shape.heightB * std::cos(foldB), -shape.heightB * std::sin(foldB);
  return positions;
}

Vector12 rigidlyMoved(const Vector12& positions, const Matrix3& rotation, const Vector3& offset) {
  Vector12 moved;
  for (int k = 0; k < 4; ++k)
    moved.segment<3>(3 * k) = rotation * positions.segment<3>(3 * k) + offset;
  return moved;
}

// Velocities of the rigid motion v = omega x r + c at the given points.
Vector rigidVelocities(const Vector& positions, const Vector3& spin, const Vector3& drift) {
  Vector velocities(positions.size());
  for (Eigen::Index k = 0; k < positions.size() / 3; ++k) {
    velocities.segment<3>(3 * k) = spin.cross(Vector3(positions.segment<3>(3 * k))) + drift;
  }
  return velocities;
}

struct Stencil {
  Vector12 positions;
  double angle;  // the fold built in, rad
};

// A random stencil with a fold of up to +-2.5 rad, rigidly moved to a random place.
Stencil randomStencil(std::mt19937& generator) {
  const StencilShape shape = randomShape(generator);
  const double foldA = uniform(generator, -1.25, 1.25), foldB = uniform(generator, -1.25, 1.25);
  const Matrix3 rotation = randomRotation(generator);
  const Vector3 offset = uniformVector(generator, 3, -1.0, 1.0);
  return {rigidlyMoved(foldedStencil(shape, foldA, foldB), rotation, offset), foldB - foldA};
}

const BendEnergy kBend{0.7, 0.05};  // N m and N m s; the scale s is passed per call
constexpr double kEnergyScale = 1.9;

}  // namespace

TEST_CASE(
    "bend angle: zero when flat, the fold when folded, invariant under rigid motion and "
    "relabelling",
    "[energy][bend]") {
  std::mt19937 generator(21);
  for (int trial = 0; trial < 8; ++trial) {
    const StencilShape shape = randomShape(generator);
    const Matrix3 rotation = randomRotation(generator);
    const Vector3 offset = uniformVector(generator, 3, -2.0, 2.0);
    const double fold = uniform(generator, -2.5, 2.5);
    INFO("trial " << trial << ", fold " << fold);
    CHECK(std::abs(bendAngle(foldedStencil(shape, 0.0, 0.0))) < 1e-14);
    CHECK(std::abs(bendAngle(rigidlyMoved(foldedStencil(shape, 0.0, 0.0), rotation, offset))) <
          1e-12);
    // The same fold made by turning either wing gives the same signed angle.
    const Vector12 movedB = foldedStencil(shape, 0.0, fold);
    const Vector12 movedA = foldedStencil(shape, -fold, 0.0);
    CHECK(bendAngle(movedB) == Approx(fold).margin(1e-12));
    CHECK(bendAngle(movedA) == Approx(fold).margin(1e-12));
    // Mirror-symmetric folds (both wings lifted by half) are a rigid motion of the above.
    CHECK(bendAngle(foldedStencil(shape, -0.5 * fold, 0.5 * fold)) == Approx(fold).margin(1e-12));
    CHECK(bendAngle(rigidlyMoved(movedB, rotation, offset)) == Approx(fold).margin(1e-12));
    // The stencil described from the other triangle: x0 <-> x1 and x2 <-> x3.
    Vector12 relabelled;
    relabelled << movedB.segment<3>(3), movedB.segment<3>(0), movedB.segment<3>(9),
        movedB.segment<3>(6);
    CHECK(bendAngle(relabelled) == Approx(fold).margin(1e-12));
  }
  // Sign convention: lifting wing A towards its normal (+z) gives a negative angle.
  CHECK(bendAngle(foldedStencil({1.0, 0.5, 0.5, 0.5, 0.5}, 0.3, 0.0)) == Approx(-0.3));
}

TEST_CASE("bend angle gradient matches finite differences of the angle", "[energy][bend]") {
  std::mt19937 generator(22);
  for (int trial = 0; trial < 10; ++trial) {
    const Stencil stencil = randomStencil(generator);
    const BendResponse response =
        kBend.evaluate(stencil.positions, Vector12::Zero(), kEnergyScale, 0.0);
    INFO("trial " << trial << ", angle " << stencil.angle);
    CHECK(response.angle == Approx(stencil.angle).margin(1e-12));
    auto angle = [](const Eigen::VectorXd& x) { return bendAngle(Vector12(x)); };
    CHECK_JACOBIAN_CLOSE(compareGradient(angle, stencil.positions, response.angleGradient), 1e-6);
  }
}

TEST_CASE("bend force is minus the energy gradient, damping Jacobian is -dampingScale g g^T",
          "[energy][bend]") {
  std::mt19937 generator(23);
  const BendEnergy undamped{kBend.stiffness, 0.0};
  for (const double restAngle : {0.0, 0.4}) {
    for (int trial = 0; trial < 8; ++trial) {
      const Stencil stencil = randomStencil(generator);
      const Vector12 velocities = uniformVector(generator, 12, -1.0, 1.0);
      INFO("trial " << trial << ", angle " << stencil.angle << ", rest angle " << restAngle);
      auto energy = [&](const Eigen::VectorXd& x) {
        return undamped.evaluate(Vector12(x), velocities, kEnergyScale, restAngle).energy;
      };
      const BendResponse response =
          undamped.evaluate(stencil.positions, velocities, kEnergyScale, restAngle);
      CHECK_JACOBIAN_CLOSE(compareGradient(energy, stencil.positions, -response.force), 1e-6);

      auto minusForceOfVelocity = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
        return -kBend.evaluate(stencil.positions, Vector12(v), kEnergyScale, restAngle).force;
      };
      const BendResponse damped =
          kBend.evaluate(stencil.positions, velocities, kEnergyScale, restAngle);
      const Matrix12 damping =
          damped.dampingScale * damped.angleGradient * damped.angleGradient.transpose();
      CHECK(damped.dampingScale > 0.0);
      CHECK_JACOBIAN_CLOSE(compareJacobian(minusForceOfVelocity, velocities, damping), 1e-6);
    }
  }
}

TEST_CASE("bend stiffness is Gauss-Newton: exact at the rest angle, not when folded",
          "[energy][bend]") {
  std::mt19937 generator(24);
  const BendEnergy undamped{kBend.stiffness, 0.0};
  auto minusForce = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return -undamped.evaluate(Vector12(x), Vector12::Zero(), kEnergyScale, 0.0).force;
  };
  auto gaussNewton = [&](const Vector12& x) -> Matrix12 {
    const BendResponse response = undamped.evaluate(x, Vector12::Zero(), kEnergyScale, 0.0);
    return response.stiffnessScale * response.angleGradient * response.angleGradient.transpose();
  };
  for (int trial = 0; trial < 6; ++trial) {
    const StencilShape shape = randomShape(generator);
    const Matrix3 rotation = randomRotation(generator);
    const Vector3 offset = uniformVector(generator, 3, -1.0, 1.0);
    INFO("trial " << trial);
    // At theta = theta0 the dropped term s k (theta - theta0) d2theta/dx2 vanishes.
    const Vector12 flat = rigidlyMoved(foldedStencil(shape, 0.0, 0.0), rotation, offset);
    CHECK_JACOBIAN_CLOSE(compareJacobian(minusForce, flat, gaussNewton(flat)), 1e-6);
    // Folded by 1.5 rad the exact Jacobian holds that term and differs visibly.
    const Vector12 folded = rigidlyMoved(foldedStencil(shape, -0.75, 0.75), rotation, offset);
    const largesteps::testing::JacobianComparison comparison =
        compareJacobian(minusForce, folded, gaussNewton(folded));
    INFO(comparison.describe());
    CHECK(comparison.relativeError > 0.05);
    // A rank-one matrix with a positive scale: positive semidefinite at any angle.
    CHECK(smallestEigenvalueRatio(gaussNewton(folded)) >= -1e-9);
  }
}

TEST_CASE("no element force at rest or under rigid motion", "[energy][invariants]") {
  std::mt19937 generator(31);
  const StretchEnergy stretch{5000.0, 250.0};
  const ShearEnergy shear{500.0, 25.0};
  for (int trial = 0; trial < 5; ++trial) {
    INFO("trial " << trial);
    const Triangle triangle = randomTriangle(generator);
    const double area = triangle.constants.restArea;
    auto force = [&](const Vector& x, const Vector& v) {
      const TriangleDeformation deformation = triangleDeformation(triangle.constants, x, v);
      MembraneResponse response = stretch.evaluate(deformation, area, HessianMode::Exact);
      response += shear.evaluate(deformation, area, HessianMode::Exact);
      return cornerForce(triangle, response);
    };
    // Force scale: a 1% strain of this triangle, k a |dw|.
    const double scale = 0.01 * stretch.stiffness * area * triangle.map.cwiseAbs().maxCoeff();
    const Vector rest = deformedCorners(triangle, {"rest", 1.0, 1.0, 0.0}, 0.0, generator);
    const Vector3 spin = uniformVector(generator, 3, -2.0, 2.0);
    const Vector3 drift = uniformVector(generator, 3, -2.0, 2.0);
    CHECK(force(rest, Vector::Zero(9)).norm() < 1e-9 * scale);
    CHECK(force(rest, rigidVelocities(rest, spin, drift)).norm() < 1e-9 * scale);
    // A deformed triangle moving rigidly: Cdot = 0, so only the elastic force remains.
    const Vector deformed = deformedCorners(triangle, kStrainCases[2], 0.01, generator);
    const Vector elasticOnly = force(deformed, Vector::Zero(9));
    CHECK(elasticOnly.norm() > scale);
    CHECK((force(deformed, rigidVelocities(deformed, spin, drift)) - elasticOnly).norm() <
          1e-9 * elasticOnly.norm());

    const StencilShape shape = randomShape(generator);
    const Vector12 flat = rigidlyMoved(foldedStencil(shape, 0.0, 0.0), randomRotation(generator),
                                       uniformVector(generator, 3, -1.0, 1.0));
    const Vector12 folded = rigidlyMoved(foldedStencil(shape, 0.4, -0.9), randomRotation(generator),
                                         uniformVector(generator, 3, -1.0, 1.0));
    const double bendScale = 0.01 * kBend.stiffness * kEnergyScale;  // 0.01 rad of bend per metre
    CHECK(kBend.evaluate(flat, rigidVelocities(flat, spin, drift), kEnergyScale, 0.0).force.norm() <
          1e-9 * bendScale);
    const Vector12 bendElastic = kBend.evaluate(folded, Vector12::Zero(), kEnergyScale, 0.0).force;
    const Vector12 bendMoving =
        kBend.evaluate(folded, rigidVelocities(folded, spin, drift), kEnergyScale, 0.0).force;
    CHECK(bendElastic.norm() > bendScale);
    CHECK((bendMoving - bendElastic).norm() < 1e-9 * bendElastic.norm());
  }
}

TEST_CASE("element forces have zero sum and zero torque", "[energy][invariants]") {
  std::mt19937 generator(32);
  for (const MembraneTerm& term : membraneTerms(0.05)) {
    for (const StrainCase& strain : kStrainCases) {
      const Triangle triangle = randomTriangle(generator);
      const Vector positions = deformedCorners(triangle, strain, 0.02, generator);
      const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
      const Vector forces = cornerForce(
          triangle, term.evaluate(triangleDeformation(triangle.constants, positions, velocities),
                                  triangle.constants.restArea, HessianMode::Exact));
      const auto [netForce, netTorque] = netForceAndTorque(positions, forces);
      INFO(term.name << ", " << strain.name);
      CHECK(netForce < 1e-12);
      CHECK(netTorque < 1e-12);
    }
  }
  for (int trial = 0; trial < 5; ++trial) {
    const Stencil stencil = randomStencil(generator);
    const Vector12 velocities = uniformVector(generator, 12, -1.0, 1.0);
    const Vector forces = kBend.evaluate(stencil.positions, velocities, kEnergyScale, 0.3).force;
    const auto [netForce, netTorque] = netForceAndTorque(stencil.positions, forces);
    INFO("bend trial " << trial);
    CHECK(netForce < 1e-12);
    CHECK(netTorque < 1e-12);
  }
}
