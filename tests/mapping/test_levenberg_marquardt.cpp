// The lifter's Levenberg-Marquardt solver alone (levenberg_marquardt.hpp): known minima of a
// curve fit and of Rosenbrock's valley, steps into undefined residuals refused, the iteration
// budget respected.
#include "gapf/mapping/levenberg_marquardt.hpp"

#include <gtest/gtest.h>

#include <cmath>

using gapf::mapping::levenbergMarquardt;
using gapf::mapping::LmProblem;

TEST(LevenbergMarquardt, RecoversAnExponentialDecayFromExactSamples) {
  LmProblem<2> p;
  p.residuals = [](const Eigen::Vector2d& q, Eigen::VectorXd& r) {
    r.resize(20);
    for (int i = 0; i < 20; ++i) {
      const double t = 0.25 * i;
      r[i] = q[0] * std::exp(-q[1] * t) - 3.0 * std::exp(-0.7 * t);
    }
    return true;
  };
  p.step = [](int) { return 1e-6; };
  Eigen::Vector2d q(1.0, 0.2);
  Eigen::VectorXd r;
  ASSERT_TRUE(p.residuals(q, r));
  const double cost = levenbergMarquardt(p, q, r);
  EXPECT_NEAR(q[0], 3.0, 1e-6);
  EXPECT_NEAR(q[1], 0.7, 1e-6);
  EXPECT_LT(cost, 1e-12);
  EXPECT_NEAR(r.squaredNorm(), cost, 1e-18);
}

TEST(LevenbergMarquardt, FollowsRosenbrocksValleyToItsMinimum) {
  LmProblem<2> p;
  p.residuals = [](const Eigen::Vector2d& q, Eigen::VectorXd& r) {
    r.resize(2);
    r << 10.0 * (q[1] - q[0] * q[0]), 1.0 - q[0];
    return true;
  };
  p.step = [](int) { return 1e-7; };
  p.iterations = 200;
  Eigen::Vector2d q(-1.2, 1.0);
  Eigen::VectorXd r;
  p.residuals(q, r);
  levenbergMarquardt(p, q, r);
  EXPECT_NEAR(q[0], 1.0, 1e-5);
  EXPECT_NEAR(q[1], 1.0, 1e-5);
}

TEST(LevenbergMarquardt, RefusesStepsIntoUndefinedResidualsAndKeepsItsBudget) {
  // The minimum of (x - (-2))^2 lies where the residuals are undefined (x < 0): the fit stays in
  // x >= 0 and ends no worse than it started.
  LmProblem<1> p;
  p.residuals = [](const Eigen::Matrix<double, 1, 1>& q, Eigen::VectorXd& r) {
    if (q[0] < 0.0) return false;
    r.resize(1);
    r[0] = q[0] + 2.0;
    return true;
  };
  p.step = [](int) { return 1e-6; };
  Eigen::Matrix<double, 1, 1> q(5.0);
  Eigen::VectorXd r;
  p.residuals(q, r);
  const double cost = levenbergMarquardt(p, q, r);
  EXPECT_GE(q[0], 0.0);
  EXPECT_LT(q[0], 5.0);
  EXPECT_LE(cost, 49.0);
  // No iterations: nothing moves.
  p.iterations = 0;
  Eigen::Matrix<double, 1, 1> q0(5.0);
  p.residuals(q0, r);
  EXPECT_EQ(levenbergMarquardt(p, q0, r), 49.0);
  EXPECT_EQ(q0[0], 5.0);
}
