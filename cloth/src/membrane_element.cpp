#include "largesteps/cloth/membrane_element.h"

#include <algorithm>
#include <cmath>

namespace largesteps::cloth {
namespace {

// Below this length of wu or wv (dimensionless) the axis has collapsed, its direction is
// undefined, and it carries no stretch force (as in stretch_energy.cpp).
constexpr double kDegenerateLength = 1e-12;
// Below this squared length wu + wv or wu - wv has no direction; the projected shear's term
// along it then vanishes (see shearForm).
constexpr double kTinySquaredLength = 1e-300;

// One 3x3 block of an F-space matrix, as its coordinates in the basis
//   I, wu wu^T, wv wv^T, wu wv^T + wv wu^T, wv wu^T - wu wv^T.
struct BlockForm {
  double identity = 0.0;
  double alongU = 0.0;
  double alongV = 0.0;
  double crossSymmetric = 0.0;
  double crossAntisymmetric = 0.0;  // zero in the symmetric blocks UU and VV
};

// A symmetric F-space matrix [[UU, UV], [UV^T, VV]] (rows and columns ordered wu, wv).
struct MatrixForm {
  BlockForm u, v, mixed;  // UU, VV, UV
};

// Stretch along one axis w (wu or wv) with C = |w| - rest, Cdot = w^ . wRate (the paper's
// equation 10 per unit rest area, stretch_energy.h):
//   stress   = a (k C + kd Cdot) w / |w|                     = stressScale w
//   K block  = a [ c I + (k - c) w w^T / |w|^2 ],  c = (k C + kd Cdot) / |w|
//   D block  = a kd w w^T / |w|^2
// c is the coefficient of the projector across w, clamped at zero when projected: the exact
// positive semidefinite part, since w w^T / |w|^2 and I - w w^T / |w|^2 are orthogonal
// projectors. All zero for a collapsed axis.
struct StretchAxis {
  double stressScale = 0.0;   // N m
  double identity = 0.0;      // K: coefficient of I
  double along = 0.0;         // K: coefficient of w w^T
  double dampingAlong = 0.0;  // D: coefficient of w w^T
};

inline StretchAxis stretchAxis(const StretchEnergy& stretch, const Vector3& w, const Vector3& rate,
                               double rest, double area, bool project) {
  StretchAxis axis;
  const double lengthSquared = w.squaredNorm();
  const double length = std::sqrt(lengthSquared);
  if (length < kDegenerateLength) return axis;
  const double inverseLength = 1.0 / length;
  const double inverseLengthSquared = inverseLength * inverseLength;
  const double condition = length - rest;
  const double conditionRate = w.dot(rate) * inverseLength;
  const double tension = stretch.stiffness * condition + stretch.dampingCoefficient * conditionRate;
  const double across = (project ? std::max(tension, 0.0) : tension) * inverseLength;
  axis.stressScale = area * tension * inverseLength;
  axis.identity = area * across;
  axis.along = area * (stretch.stiffness - across) * inverseLengthSquared;
  axis.dampingAlong = area * stretch.dampingCoefficient * inverseLengthSquared;
  return axis;
}

// The shear stiffness k g g^T + sigma J per unit rest area, g = (wv; wu), J = [[0, I], [I, 0]]
// (shear_energy.h), or its positive semidefinite part, as the five numbers of
//   UU = diagonalIdentity I + even (wu wu^T + wv wv^T) + odd X + gradient wv wv^T
//   VV = diagonalIdentity I + even (wu wu^T + wv wv^T) + odd X + gradient wu wu^T
//   UV = mixedIdentity I + odd (wu wu^T + wv wv^T) + even X + gradient wv wu^T
// with X = wu wv^T + wv wu^T (and wv wu^T = (X + Y) / 2). Exact: gradient = k,
// mixedIdentity = sigma, the rest zero.
//
// The projection in closed form (the eigen-structure Kim 2020, "A Finite Element Formulation
// of Baraff-Witkin Cloth", describes; derived here for this energy). J is +1 on (e, e) and -1 on
// (e, -e). With s = wu + wv and d = wu - wv, g = (P; Q) in those two eigenspaces up to the
// factor sqrt(k), |P|^2 = k |s|^2 / 2 and |Q|^2 = k |d|^2 / 2, and the matrix splits into
//   sigma on the two directions of the +1 space orthogonal to (s, s),
//   -sigma on the two directions of the -1 space orthogonal to (d, -d),
//   B = [[sigma + |P|^2, |P||Q|], [|P||Q|, |Q|^2 - sigma]] on the plane of (s, s) and (d, -d).
// B's eigenvalues are trace/2 +- sqrt(disc), disc = (sigma + k C)^2 + |P|^2 |Q|^2 (C = wu . wv,
// so |P|^2 - |Q|^2 = 2 k C), and its determinant is -sigma (sigma + 2 k C); the smaller
// eigenvalue is determinant / larger, which does not cancel as trace/2 - sqrt(disc) would. When
// it is negative, B's positive part is alpha (B - smaller I), alpha = larger / (larger -
// smaller), so in all cases
//   PSD = max(sigma, 0) Pi+ + max(-sigma, 0) Pi- + alpha k g g^T + cs Pi_s + cd Pi_d,
// with Pi+-, the projectors onto the eigenspaces of J, Pi_s, Pi_d onto (s, s) and (d, -d), and
//   cs = alpha sigma + beta - max(sigma, 0),  cd = -alpha sigma + beta - max(-sigma, 0),
//   beta = -alpha smaller (alpha = 1 and beta = 0 when B is already positive semidefinite).
// cs vanishes as s does (and cd as d does), so a vanishing s or d never needs a direction. In
// blocks Pi_s = [[s s^T, s s^T], [s s^T, s s^T]] / (2 |s|^2), Pi_d likewise with signs -, and
// s s^T = wu wu^T + wv wv^T + X, d d^T = wu wu^T + wv wv^T - X, which gives the form above with
// even, odd = (cs / |s|^2 +- cd / |d|^2) / 2.
struct ShearForm {
  double diagonalIdentity = 0.0;
  double mixedIdentity = 0.0;
  double even = 0.0;
  double odd = 0.0;
  double gradient = 0.0;
};

inline ShearForm shearForm(double stiffness, const Vector3& wu, const Vector3& wv, double condition,
                           double sigma, bool project) {
  ShearForm form;
  if (!project) {
    form.mixedIdentity = sigma;
    form.gradient = stiffness;
    return form;
  }
  const double sumSquared = (wu + wv).squaredNorm();
  const double differenceSquared = (wu - wv).squaredNorm();
  const double plusSquared = 0.5 * stiffness * sumSquared;          // |P|^2
  const double minusSquared = 0.5 * stiffness * differenceSquared;  // |Q|^2
  const double halfGap = sigma + stiffness * condition;
  const double larger = 0.5 * (plusSquared + minusSquared) +
                        std::sqrt(halfGap * halfGap + plusSquared * minusSquared);
  if (!(larger > 0.0)) return form;  // g = 0 and sigma = 0: no shear stiffness at all
  // smaller = determinant / larger < 0 exactly when the determinant is; then
  // alpha = larger^2 / (larger^2 - determinant) and beta = -alpha smaller, one division.
  const double determinant = -sigma * (sigma + 2.0 * stiffness * condition);
  double alpha = 1.0, beta = 0.0;
  if (determinant < 0.0) {
    const double inverse = 1.0 / (larger * larger - determinant);
    alpha = larger * larger * inverse;
    beta = -determinant * larger * inverse;
  }
  const double sumCoefficient = alpha * sigma + beta - std::max(sigma, 0.0);
  const double differenceCoefficient = -alpha * sigma + beta - std::max(-sigma, 0.0);
  const double perSum = sumSquared > kTinySquaredLength ? sumCoefficient / sumSquared : 0.0;
  const double perDifference =
      differenceSquared > kTinySquaredLength ? differenceCoefficient / differenceSquared : 0.0;
  form.diagonalIdentity = 0.5 * std::abs(sigma);
  form.mixedIdentity = 0.5 * sigma;
  form.even = 0.5 * (perSum + perDifference);
  form.odd = 0.5 * (perSum - perDifference);
  form.gradient = alpha * stiffness;
  return form;
}

// Entries of the basis matrices for one (wu, wv), upper triangles in the order
// (0,0) (0,1) (0,2) (1,1) (1,2) (2,2); the antisymmetric one's (0,1) (0,2) (1,2).
struct Basis {
  double alongU[6], alongV[6], crossSymmetric[6], crossAntisymmetric[3];

  Basis(const Vector3& wu, const Vector3& wv) {
    const double p01 = wu[0] * wv[1], p10 = wu[1] * wv[0];
    const double p02 = wu[0] * wv[2], p20 = wu[2] * wv[0];
    const double p12 = wu[1] * wv[2], p21 = wu[2] * wv[1];
    alongU[0] = wu[0] * wu[0], alongU[1] = wu[0] * wu[1], alongU[2] = wu[0] * wu[2];
    alongU[3] = wu[1] * wu[1], alongU[4] = wu[1] * wu[2], alongU[5] = wu[2] * wu[2];
    alongV[0] = wv[0] * wv[0], alongV[1] = wv[0] * wv[1], alongV[2] = wv[0] * wv[2];
    alongV[3] = wv[1] * wv[1], alongV[4] = wv[1] * wv[2], alongV[5] = wv[2] * wv[2];
    crossSymmetric[0] = 2.0 * (wu[0] * wv[0]), crossSymmetric[1] = p01 + p10;
    crossSymmetric[2] = p02 + p20, crossSymmetric[3] = 2.0 * (wu[1] * wv[1]);
    crossSymmetric[4] = p12 + p21, crossSymmetric[5] = 2.0 * (wu[2] * wv[2]);
    crossAntisymmetric[0] = p10 - p01, crossAntisymmetric[1] = p20 - p02;
    crossAntisymmetric[2] = p21 - p12;
  }

  // The symmetric part of a block, upper triangle.
  void symmetricPart(const BlockForm& form, double upper[6]) const {
    for (int k = 0; k < 6; ++k) {
      upper[k] = form.alongU * alongU[k] + form.alongV * alongV[k] +
                 form.crossSymmetric * crossSymmetric[k];
    }
    upper[0] += form.identity, upper[3] += form.identity, upper[5] += form.identity;
  }

  // A block without antisymmetric term: exactly symmetric.
  void symmetricBlock(const BlockForm& form, RowMajorMatrix3& block) const {
    double upper[6];
    symmetricPart(form, upper);
    double* entry = block.data();
    entry[0] = upper[0], entry[1] = entry[3] = upper[1], entry[2] = entry[6] = upper[2];
    entry[4] = upper[3], entry[5] = entry[7] = upper[4], entry[8] = upper[5];
  }

  // A block with antisymmetric term, and its transpose.
  void generalBlock(const BlockForm& form, RowMajorMatrix3& block,
                    RowMajorMatrix3& transposed) const {
    double upper[6];
    symmetricPart(form, upper);
    const double twist01 = form.crossAntisymmetric * crossAntisymmetric[0];
    const double twist02 = form.crossAntisymmetric * crossAntisymmetric[1];
    const double twist12 = form.crossAntisymmetric * crossAntisymmetric[2];
    double* entry = block.data();
    entry[0] = upper[0], entry[1] = upper[1] + twist01, entry[2] = upper[2] + twist02;
    entry[3] = upper[1] - twist01, entry[4] = upper[3], entry[5] = upper[4] + twist12;
    entry[6] = upper[2] - twist02, entry[7] = upper[4] - twist12, entry[8] = upper[5];
    double* mirror = transposed.data();
    mirror[0] = entry[0], mirror[1] = entry[3], mirror[2] = entry[6];
    mirror[3] = entry[1], mirror[4] = entry[4], mirror[5] = entry[7];
    mirror[6] = entry[2], mirror[7] = entry[5], mirror[8] = entry[8];
  }
};

// Block (a, b) of G^T M G: G_a = (dwu_a I; dwv_a I), so the block is
// dwu_a dwu_b UU + dwu_a dwv_b UV + dwv_a dwu_b UV^T + dwv_a dwv_b VV.
inline BlockForm cornerBlock(const MatrixForm& matrix, double uA, double vA, double uB, double vB) {
  const double uu = uA * uB, vv = vA * vB;
  const double mixedSum = uA * vB + vA * uB, mixedDifference = uA * vB - vA * uB;
  return {uu * matrix.u.identity + vv * matrix.v.identity + mixedSum * matrix.mixed.identity,
          uu * matrix.u.alongU + vv * matrix.v.alongU + mixedSum * matrix.mixed.alongU,
          uu * matrix.u.alongV + vv * matrix.v.alongV + mixedSum * matrix.mixed.alongV,
          uu * matrix.u.crossSymmetric + vv * matrix.v.crossSymmetric +
              mixedSum * matrix.mixed.crossSymmetric,
          mixedDifference * matrix.mixed.crossAntisymmetric};
}

// One triangle's contribution, written in place (membraneContribution).
inline void computeContribution(const StretchEnergy& stretch, const ShearEnergy& shear,
                                bool project, const TriangleConstants& triangle,
                                const TriangleDeformation& deformation, const Vector3& correctionU,
                                const Vector3& correctionV, const SystemCoefficients& coefficients,
                                TriangleContribution& contribution) {
  const double area = triangle.restArea;
  const Vector3& wu = deformation.wu;
  const Vector3& wv = deformation.wv;
  const StretchAxis axisU =
      stretchAxis(stretch, wu, deformation.wuRate, stretch.restU, area, project);
  const StretchAxis axisV =
      stretchAxis(stretch, wv, deformation.wvRate, stretch.restV, area, project);

  // Shear C = wu . wv: stress a sigma g, D = a kd g g^T, sigma = k C + kd Cdot.
  const double condition = wu.dot(wv);
  const double conditionRate = deformation.wuRate.dot(wv) + wu.dot(deformation.wvRate);
  const double sigma = shear.stiffness * condition + shear.dampingCoefficient * conditionRate;
  const ShearForm form = shearForm(shear.stiffness, wu, wv, condition, sigma, project);
  const double shearStress = area * sigma;
  const double shearDamping = area * shear.dampingCoefficient;

  // K_F and D_F in the basis I, wu wu^T, wv wv^T, X, Y (membrane_element.h).
  const double diagonalIdentity = area * form.diagonalIdentity;
  const double even = area * form.even, odd = area * form.odd;
  const double gradient = area * form.gradient;
  const MatrixForm stiffness{
      {axisU.identity + diagonalIdentity, even + axisU.along, even + gradient, odd, 0.0},
      {axisV.identity + diagonalIdentity, even + gradient, even + axisV.along, odd, 0.0},
      {area * form.mixedIdentity, odd, odd, even + 0.5 * gradient, 0.5 * gradient}};
  const double dampingScale = coefficients.dampingScale;
  const double stiffnessScale = coefficients.stiffnessScale;
  const MatrixForm matrix{
      {stiffnessScale * stiffness.u.identity,
       stiffnessScale * stiffness.u.alongU + dampingScale * axisU.dampingAlong,
       stiffnessScale * stiffness.u.alongV + dampingScale * shearDamping,
       stiffnessScale * stiffness.u.crossSymmetric, 0.0},
      {stiffnessScale * stiffness.v.identity,
       stiffnessScale * stiffness.v.alongU + dampingScale * shearDamping,
       stiffnessScale * stiffness.v.alongV + dampingScale * axisV.dampingAlong,
       stiffnessScale * stiffness.v.crossSymmetric, 0.0},
      {stiffnessScale * stiffness.mixed.identity, stiffnessScale * stiffness.mixed.alongU,
       stiffnessScale * stiffness.mixed.alongV,
       stiffnessScale * stiffness.mixed.crossSymmetric + dampingScale * 0.5 * shearDamping,
       stiffnessScale * stiffness.mixed.crossAntisymmetric + dampingScale * 0.5 * shearDamping}};

  // The right-hand side in F-space, forceScale stress + correctionScale K_F c with c = G w,
  // gathered as multiples of wu, wv, cu and cv: a block of the basis applied to a vector c is
  //   identity c + (alongU wu.c + (crossSymmetric - crossAntisymmetric) wv.c) wu
  //              + (alongV wv.c + (crossSymmetric + crossAntisymmetric) wu.c) wv,
  // and UV^T flips the antisymmetric term.
  const double forceScale = coefficients.forceScale;
  double rightUOfWu = forceScale * axisU.stressScale, rightUOfWv = forceScale * shearStress;
  double rightVOfWu = forceScale * shearStress, rightVOfWv = forceScale * axisV.stressScale;
  const double correctionScale = coefficients.correctionScale;
  Vector3 rightU, rightV;
  if (correctionScale != 0.0) {
    const BlockForm& u = stiffness.u;
    const BlockForm& v = stiffness.v;
    const BlockForm& mixed = stiffness.mixed;
    const double wuDotU = wu.dot(correctionU), wvDotU = wv.dot(correctionU);
    const double wuDotV = wu.dot(correctionV), wvDotV = wv.dot(correctionV);
    const double mixedMinus = mixed.crossSymmetric - mixed.crossAntisymmetric;
    const double mixedPlus = mixed.crossSymmetric + mixed.crossAntisymmetric;
    // (K c)_u = UU cu + UV cv and (K c)_v = UV^T cu + VV cv.
    rightUOfWu += correctionScale * (u.alongU * wuDotU + u.crossSymmetric * wvDotU +
                                     mixed.alongU * wuDotV + mixedMinus * wvDotV);
    rightUOfWv += correctionScale * (u.alongV * wvDotU + u.crossSymmetric * wuDotU +
                                     mixed.alongV * wvDotV + mixedPlus * wuDotV);
    rightVOfWu += correctionScale * (mixed.alongU * wuDotU + mixedPlus * wvDotU +
                                     v.alongU * wuDotV + v.crossSymmetric * wvDotV);
    rightVOfWv += correctionScale * (mixed.alongV * wvDotU + mixedMinus * wuDotU +
                                     v.alongV * wvDotV + v.crossSymmetric * wuDotV);
    const double uOfU = correctionScale * u.identity,
                 mixedOfBoth = correctionScale * mixed.identity;
    const double vOfV = correctionScale * v.identity;
    rightU = rightUOfWu * wu + rightUOfWv * wv + uOfU * correctionU + mixedOfBoth * correctionV;
    rightV = rightVOfWu * wu + rightVOfWv * wv + mixedOfBoth * correctionU + vOfV * correctionV;
  } else {
    rightU = rightUOfWu * wu + rightUOfWv * wv;
    rightV = rightVOfWu * wu + rightVOfWv * wv;
  }

  const auto& du = triangle.dwu;
  const auto& dv = triangle.dwv;
  contribution.rightHandSide[0] = -(du[1] * rightU + dv[1] * rightV);
  contribution.rightHandSide[1] = -(du[2] * rightU + dv[2] * rightV);
  const Basis basis(wu, wv);
  basis.symmetricBlock(cornerBlock(matrix, du[1], dv[1], du[1], dv[1]), contribution.block11);
  basis.generalBlock(cornerBlock(matrix, du[1], dv[1], du[2], dv[2]), contribution.block12,
                     contribution.block21);
  basis.symmetricBlock(cornerBlock(matrix, du[2], dv[2], du[2], dv[2]), contribution.block22);
}

}  // namespace

TriangleContribution membraneContribution(const StretchEnergy& stretch, const ShearEnergy& shear,
                                          HessianMode mode, const TriangleConstants& triangle,
                                          const TriangleDeformation& deformation,
                                          const Vector3& correctionU, const Vector3& correctionV,
                                          const SystemCoefficients& coefficients) {
  TriangleContribution contribution;
  computeContribution(stretch, shear, mode == HessianMode::PositiveSemidefinite, triangle,
                      deformation, correctionU, correctionV, coefficients, contribution);
  return contribution;
}

void evaluateMembraneElements(const StretchEnergy& stretch, const ShearEnergy& shear,
                              HessianMode mode, const std::vector<TriangleConstants>& triangles,
                              Index begin, Index end, const Vector& positions,
                              const Vector& velocities, const Vector& correction,
                              const SystemCoefficients& coefficients,
                              std::vector<TriangleContribution>& contributions) {
  const bool correct = coefficients.correctionScale != 0.0;
  const bool project = mode == HessianMode::PositiveSemidefinite;
  for (Index t = begin; t < end; ++t) {
    const TriangleConstants& triangle = triangles[t];
    // F, its rate and G w, each summed over the corners in the order deformationGradient uses.
    TriangleDeformation deformation{Vector3::Zero(), Vector3::Zero(), Vector3::Zero(),
                                    Vector3::Zero()};
    Vector3 correctionU = Vector3::Zero(), correctionV = Vector3::Zero();
    for (int corner = 0; corner < 3; ++corner) {
      const Index index = triangle.particles[corner];
      const double du = triangle.dwu[corner], dv = triangle.dwv[corner];
      const auto x = particle(positions, index);
      const auto v = particle(velocities, index);
      deformation.wu += du * x;
      deformation.wv += dv * x;
      deformation.wuRate += du * v;
      deformation.wvRate += dv * v;
      if (correct) {
        const auto w = particle(correction, index);
        correctionU += du * w;
        correctionV += dv * w;
      }
    }
    computeContribution(stretch, shear, project, triangle, deformation, correctionU, correctionV,
                        coefficients, contributions[t]);
  }
}

}  // namespace largesteps::cloth
