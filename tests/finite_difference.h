#pragma once
// Test helpers: central finite differences with a step sweep, and seeded random states.
//
// A force is checked against its energy, and a Jacobian against its force, by comparing the
// analytic matrix with central differences (f(x + eps e_j) - f(x - eps e_j)) / 2 eps for several
// steps. Truncation error shrinks like eps^2 and round-off grows like 1/eps, so no single step
// suits every function; the sweep keeps the best one. The error is the largest entry difference
// divided by the largest analytic entry (a norm-wise relative error: entry-wise relative errors
// blow up on entries that are zero analytically). describe() names the worst entry so a failing
// check says where it is wrong and by how much.
//
// Every random state in the tests comes from a std::mt19937 with a fixed seed.

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>

namespace largesteps::testing {

inline constexpr std::array<double, 4> kFiniteDifferenceSteps{1e-4, 1e-5, 1e-6, 1e-7};

// Central-difference Jacobian of `function` (R^n -> R^m, Eigen::VectorXd in and out) at `point`.
// Divides by the step actually taken, (x + eps) - (x - eps), which is not exactly 2 eps.
template <typename Function>
Eigen::MatrixXd centralDifferenceJacobian(const Function& function, const Eigen::VectorXd& point,
                                          double step) {
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd probe = point;
  for (Eigen::Index column = 0; column < point.size(); ++column) {
    const double above = point(column) + step;
    const double below = point(column) - step;
    probe(column) = above;
    const Eigen::VectorXd plus = function(probe);
    probe(column) = below;
    const Eigen::VectorXd minus = function(probe);
    probe(column) = point(column);
    if (column == 0)
      jacobian.resize(plus.size(), point.size());
    jacobian.col(column) = (plus - minus) / (above - below);
  }
  return jacobian;
}

struct JacobianComparison {
  double relativeError = std::numeric_limits<double>::infinity();  // at the best step
  double step = 0.0;                                               // the best step
  double scale = 0.0;  // largest |analytic| entry (or |numeric| if analytic is zero)
  Eigen::Index worstRow = 0, worstColumn = 0;  // the worst entry at the best step
  double analyticValue = 0.0, numericValue = 0.0;
  std::string problem;  // non-empty when the shapes disagree

  std::string describe() const {
    std::ostringstream text;
    if (!problem.empty())
      return problem;
    text.precision(10);
    text << "relative error " << relativeError << " at step " << step << "; worst entry ("
         << worstRow << ", " << worstColumn << "): analytic " << analyticValue
         << ", finite difference " << numericValue << ", difference "
         << analyticValue - numericValue << ", scale " << scale;
    return text.str();
  }
};

// Keeps `numeric` in `best` if it is closer to `analytic` than the best step so far.
inline void keepBetter(const Eigen::MatrixXd& numeric, const Eigen::MatrixXd& analytic, double step,
                       JacobianComparison& best) {
  if (numeric.rows() != analytic.rows() || numeric.cols() != analytic.cols()) {
    std::ostringstream text;
    text << "finite-difference Jacobian is " << numeric.rows() << " x " << numeric.cols()
         << ", analytic is " << analytic.rows() << " x " << analytic.cols();
    best.problem = text.str();
    best.relativeError = std::numeric_limits<double>::infinity();
    return;
  }
  // A zero analytic matrix must not pass against a nonzero numeric one: fall back to the
  // numeric scale, so such a mismatch reports an error of 1.
  double scale = analytic.cwiseAbs().maxCoeff();
  if (scale == 0.0)
    scale = numeric.cwiseAbs().maxCoeff();
  Eigen::Index row = 0, column = 0;
  const double worst = (numeric - analytic).cwiseAbs().maxCoeff(&row, &column);
  const double error = scale > 0.0 ? worst / scale : 0.0;
  if (best.problem.empty() && error < best.relativeError) {
    best.relativeError = error;
    best.step = step;
    best.scale = scale;
    best.worstRow = row;
    best.worstColumn = column;
    best.analyticValue = analytic(row, column);
    best.numericValue = numeric(row, column);
  }
}

// Compares `analytic` (m x n) with the central-difference Jacobian of `function` at `point` for
// every step of the sweep and keeps the best.
template <typename Function>
JacobianComparison compareJacobian(const Function& function, const Eigen::VectorXd& point,
                                   const Eigen::MatrixXd& analytic) {
  JacobianComparison best;
  for (double step : kFiniteDifferenceSteps) {
    keepBetter(centralDifferenceJacobian(function, point, step), analytic, step, best);
  }
  return best;
}

// The same for a scalar function (R^n -> R) and its analytic gradient (n-vector); the worst
// entry is reported as (0, component).
template <typename Function>
JacobianComparison compareGradient(const Function& function, const Eigen::VectorXd& point,
                                   const Eigen::VectorXd& gradient) {
  JacobianComparison best;
  for (double step : kFiniteDifferenceSteps) {
    Eigen::MatrixXd numeric(1, point.size());
    Eigen::VectorXd probe = point;
    for (Eigen::Index component = 0; component < point.size(); ++component) {
      const double above = point(component) + step;
      const double below = point(component) - step;
      probe(component) = above;
      const double plus = function(probe);
      probe(component) = below;
      const double minus = function(probe);
      probe(component) = point(component);
      numeric(0, component) = (plus - minus) / (above - below);
    }
    keepBetter(numeric, gradient.transpose(), step, best);
  }
  return best;
}

// Largest entry difference over the largest |expected| entry.
inline double relativeDifference(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected) {
  const double scale = expected.cwiseAbs().maxCoeff();
  const double difference = (actual - expected).cwiseAbs().maxCoeff();
  return scale > 0.0 ? difference / scale : difference;
}

// Smallest eigenvalue divided by the largest |eigenvalue| of a symmetric matrix.
inline double smallestEigenvalueRatio(const Eigen::MatrixXd& symmetric) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(symmetric, Eigen::EigenvaluesOnly);
  const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
  return largest > 0.0 ? eigen.eigenvalues().minCoeff() / largest : 0.0;
}

// Uniform entries in [low, high].
inline Eigen::VectorXd uniformVector(std::mt19937& generator, Eigen::Index size, double low,
                                     double high) {
  std::uniform_real_distribution<double> distribution(low, high);
  Eigen::VectorXd vector(size);
  for (Eigen::Index i = 0; i < size; ++i)
    vector(i) = distribution(generator);
  return vector;
}

inline double uniform(std::mt19937& generator, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(generator);
}

inline Eigen::Vector3d randomUnitVector(std::mt19937& generator) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d vector;
  do {
    vector = Eigen::Vector3d(normal(generator), normal(generator), normal(generator));
  } while (vector.norm() < 1e-3);
  return vector.normalized();
}

// A uniformly distributed rotation (normalised Gaussian quaternion).
inline Eigen::Matrix3d randomRotation(std::mt19937& generator) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond rotation(normal(generator), normal(generator), normal(generator),
                              normal(generator));
  rotation.normalize();
  return rotation.toRotationMatrix();
}

}  // namespace largesteps::testing

// Checks a JacobianComparison against a tolerance; on failure the message names the worst entry.
#define CHECK_JACOBIAN_CLOSE(comparisonExpression, tolerance) \
  do {                                                        \
    const auto& checkedComparison = (comparisonExpression);   \
    INFO(checkedComparison.describe());                       \
    CHECK(checkedComparison.relativeError <= (tolerance));    \
  } while (false)
