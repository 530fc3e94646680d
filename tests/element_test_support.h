#pragma once
// Shared helpers of the per-element tests (membrane_energy_test.cpp, bend_energy_test.cpp,
// element_invariants_test.cpp): random rest triangles with their constants and corner map
// G = dF/dx, deformed corner states, the stretch and shear terms with the damping Jacobian term
// the paper drops, and random bending stencils.
//
// A triangle's terms work on F = [wu wv] (6-vector (wu; wv)); the tests map them to the three
// corners with G = dF/dx (6 x 9, blocks dwu_k I and dwv_k I), as force_model.cpp does:
// corner force = -G^T stress, corner matrix = G^T K_F G.

#include <array>
#include <functional>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/force_model.h"

namespace largesteps::testing {

using CornerMap = Eigen::Matrix<double, 6, 9>;

struct Triangle {
  std::array<cloth::Vector2, 3> rest;
  cloth::TriangleConstants constants;
  CornerMap map;  // G
};

// A triangle with random rest (u, v) corners, its constants taken from ClothAsset itself. The
// rest area is kept above 0.01 m^2 so that dwu, dwv stay moderate.
inline Triangle randomTriangle(std::mt19937& generator) {
  Triangle triangle;
  double doubleArea = 0.0;
  do {
    for (cloth::Vector2& corner : triangle.rest) {
      corner = cloth::Vector2(uniform(generator, -0.3, 0.3), uniform(generator, -0.3, 0.3));
    }
    const cloth::Vector2 side1 = triangle.rest[1] - triangle.rest[0];
    const cloth::Vector2 side2 = triangle.rest[2] - triangle.rest[0];
    doubleArea = side1.x() * side2.y() - side2.x() * side1.y();
  } while (std::abs(doubleArea) < 0.02);
  cloth::TriangleMesh mesh;
  for (const cloth::Vector2& corner : triangle.rest)
    mesh.positions.emplace_back(corner.x(), corner.y(), 0.0);
  mesh.triangles.push_back({0, 1, 2});
  mesh.restCoordinates.push_back(triangle.rest);
  triangle.constants = cloth::ClothAsset::fromMesh(mesh)->triangles().front();
  triangle.map.setZero();
  for (int k = 0; k < 3; ++k) {
    triangle.map.block<3, 3>(0, 3 * k) = triangle.constants.dwu[k] * cloth::Matrix3::Identity();
    triangle.map.block<3, 3>(3, 3 * k) = triangle.constants.dwv[k] * cloth::Matrix3::Identity();
  }
  return triangle;
}

// Deformed states: corners x_k = R L (u_k, v_k) + t + noise with L = [[su, shear], [0, sv], [0,
// 0]].
struct StrainCase {
  const char* name;
  double scaleU, scaleV, shear;
};
inline constexpr StrainCase kStrainCases[] = {
    {"compressed", 0.7, 0.8, 0.15}, {"stretched", 1.3, 1.2, -0.2}, {"mixed", 0.85, 1.25, 0.3}};

inline cloth::Vector deformedCorners(const Triangle& triangle, const StrainCase& strain,
                                     double noise, std::mt19937& generator) {
  const cloth::Matrix3 rotation = randomRotation(generator);
  Eigen::Matrix<double, 3, 2> linear;
  linear << strain.scaleU, strain.shear, 0.0, strain.scaleV, 0.0, 0.0;
  const cloth::Vector3 offset = uniformVector(generator, 3, -1.0, 1.0);
  cloth::Vector corners(9);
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
  std::function<cloth::MembraneResponse(const cloth::TriangleDeformation&, double,
                                        cloth::HessianMode)>
      evaluate;
  std::function<cloth::Matrix9(const Triangle&, const cloth::TriangleDeformation&)> droppedTerm;
};

inline cloth::Matrix9 stretchDroppedTerm(const cloth::StretchEnergy& stretch,
                                         const Triangle& triangle,
                                         const cloth::TriangleDeformation& deformation) {
  cloth::Matrix9 dropped = cloth::Matrix9::Zero();
  const cloth::Vector3* directions[2][2] = {{&deformation.wu, &deformation.wuRate},
                                            {&deformation.wv, &deformation.wvRate}};
  for (int axis = 0; axis < 2; ++axis) {
    const cloth::Vector3& w = *directions[axis][0];
    const cloth::Vector3& rate = *directions[axis][1];
    const cloth::Vector3 unit = w.normalized();
    const cloth::Vector3 rateAcross =
        (cloth::Matrix3::Identity() - unit * unit.transpose()) * rate / w.norm();
    cloth::Vector9 conditionGradient,
        rateGradient;  // dC/dx_k = dw_k w^, dCdot/dx_k = dw_k rateAcross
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

inline cloth::Matrix9 shearDroppedTerm(const cloth::ShearEnergy& shear, const Triangle& triangle,
                                       const cloth::TriangleDeformation& deformation) {
  cloth::Vector9 conditionGradient, rateGradient;
  for (int k = 0; k < 3; ++k) {
    const double du = triangle.constants.dwu[k], dv = triangle.constants.dwv[k];
    conditionGradient.segment<3>(3 * k) = du * deformation.wv + dv * deformation.wu;
    rateGradient.segment<3>(3 * k) = du * deformation.wvRate + dv * deformation.wuRate;
  }
  return shear.dampingCoefficient * triangle.constants.restArea * conditionGradient *
         rateGradient.transpose();
}

// The calibrated stiffnesses of method.md section 9, damping as a time constant in seconds.
inline std::vector<MembraneTerm> membraneTerms(double dampingRatio) {
  std::vector<MembraneTerm> terms;
  for (const auto& [name, restU, restV] :
       {std::tuple{"stretch", 1.0, 1.0}, std::tuple{"anisotropic stretch", 0.9, 1.1}}) {
    const cloth::StretchEnergy stretch{5000.0, dampingRatio * 5000.0, restU, restV};
    terms.push_back({name,
                     [stretch](const cloth::TriangleDeformation& d, double a,
                               cloth::HessianMode m) { return stretch.evaluate(d, a, m); },
                     [stretch](const Triangle& t, const cloth::TriangleDeformation& d) {
                       return stretchDroppedTerm(stretch, t, d);
                     }});
  }
  const cloth::ShearEnergy shear{500.0, dampingRatio * 500.0};
  terms.push_back({"shear",
                   [shear](const cloth::TriangleDeformation& d, double a, cloth::HessianMode m) {
                     return shear.evaluate(d, a, m);
                   },
                   [shear](const Triangle& t, const cloth::TriangleDeformation& d) {
                     return shearDroppedTerm(shear, t, d);
                   }});
  return terms;
}

inline cloth::Vector9 cornerForce(const Triangle& triangle,
                                  const cloth::MembraneResponse& response) {
  return -triangle.map.transpose() * (response.elasticStress + response.dampingStress);
}

// ---------------------------------------------------------------------------------------------
// Bending stencils (stencil layout in cloth_asset.h: edge x0-x1, wing tips x2 and x3).

struct StencilShape {
  double edgeLength, tipA, heightA, tipB, heightB;
};

inline StencilShape randomShape(std::mt19937& generator) {
  const double length = uniform(generator, 0.5, 1.5);
  return {length, uniform(generator, -0.3, 1.3) * length, uniform(generator, 0.3, 1.0),
          uniform(generator, -0.3, 1.3) * length, uniform(generator, 0.3, 1.0)};
}

// The edge runs from the origin along +x; flat, wing A lies at y > 0 and wing B at y < 0, both
// normals +z. Each wing is then turned about the edge (the x axis) by its fold angle. The code's
// convention, measured here: bendAngle = foldB - foldA, so lifting wing A towards its normal
// gives a negative angle.
inline cloth::Vector12 foldedStencil(const StencilShape& shape, double foldA, double foldB) {
  cloth::Vector12 positions;
  positions << 0.0, 0.0, 0.0, shape.edgeLength, 0.0, 0.0, shape.tipA,
      shape.heightA * std::cos(foldA), shape.heightA * std::sin(foldA), shape.tipB,
      -shape.heightB * std::cos(foldB), -shape.heightB * std::sin(foldB);
  return positions;
}

inline cloth::Vector12 rigidlyMoved(const cloth::Vector12& positions,
                                    const cloth::Matrix3& rotation, const cloth::Vector3& offset) {
  cloth::Vector12 moved;
  for (int k = 0; k < 4; ++k)
    moved.segment<3>(3 * k) = rotation * positions.segment<3>(3 * k) + offset;
  return moved;
}

struct Stencil {
  cloth::Vector12 positions;
  double angle;  // the fold built in, rad
};

// A random stencil with a fold of up to +-2.5 rad, rigidly moved to a random place.
inline Stencil randomStencil(std::mt19937& generator) {
  const StencilShape shape = randomShape(generator);
  const double foldA = uniform(generator, -1.25, 1.25), foldB = uniform(generator, -1.25, 1.25);
  const cloth::Matrix3 rotation = randomRotation(generator);
  const cloth::Vector3 offset = uniformVector(generator, 3, -1.0, 1.0);
  return {rigidlyMoved(foldedStencil(shape, foldA, foldB), rotation, offset), foldB - foldA};
}

inline const cloth::BendEnergy kBend{0.7, 0.05};  // N m and N m s; the scale s is passed per call
inline constexpr double kEnergyScale = 1.9;

}  // namespace largesteps::testing
