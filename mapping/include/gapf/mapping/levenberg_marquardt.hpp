#pragma once
// A small Levenberg-Marquardt least-squares solver (README "Lifting", step 6): central-difference
// Jacobian, damping lambda x diag(J^T J), lambda divided by 3 after a step that lowers the cost
// and multiplied by 4 (up to 8 tries) after one that does not. The lifter's shape fit uses it;
// it is here, alone, so that it can be tested alone (tests/mapping/test_levenberg_marquardt.cpp).
#include <Eigen/Dense>

#include <algorithm>
#include <functional>

namespace gapf::mapping {

template <int N>
struct LmProblem {
  using Vec = Eigen::Matrix<double, N, 1>;
  // Fills the residuals at q; false where they are undefined (the step is then refused).
  std::function<bool(const Vec& q, Eigen::VectorXd& r)> residuals;
  // The finite-difference step of parameter j.
  std::function<double(int j)> step;
  int iterations = 30;
};

// Minimises |r(q)|^2 from q, whose residuals r must be r(q) on entry; returns the final cost with
// q and r at the solution. The residual vector's size must not change between evaluations (a
// change ends the fit, as an undefined residual does).
template <int N>
double levenbergMarquardt(const LmProblem<N>& p, Eigen::Matrix<double, N, 1>& q, Eigen::VectorXd& r) {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  Eigen::VectorXd res_try;
  for (int it = 0; it < p.iterations; ++it) {
    Eigen::MatrixXd J(r.size(), N);
    bool ok = true;
    for (int j = 0; j < N && ok; ++j) {
      const double step = p.step(j);
      Vec qp = q, qm = q;
      qp[j] += step;
      qm[j] -= step;
      Eigen::VectorXd rp, rm;
      ok = p.residuals(qp, rp) && p.residuals(qm, rm) && rp.size() == r.size() && rm.size() == r.size();
      if (ok) J.col(j) = (rp - rm) / (2.0 * step);
    }
    if (!ok) break;
    const Mat JtJ = J.transpose() * J;
    const Vec Jtr = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Mat A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal() + Vec::Constant(1e-12);
      const Vec dq = A.ldlt().solve(-Jtr);
      const Vec q_try = q + dq;
      if (dq.allFinite() && p.residuals(q_try, res_try) && res_try.size() == r.size() && res_try.squaredNorm() < cost) {
        q = q_try;
        r = res_try;
        const double gain = cost - r.squaredNorm();
        cost = r.squaredNorm();
        lambda = std::max(1e-7, lambda / 3.0);
        improved = true;
        if (gain < 1e-10 * (1.0 + cost)) it = p.iterations;  // converged
      } else {
        lambda *= 4.0;
      }
    }
    if (!improved) break;
  }
  return cost;
}

}  // namespace gapf::mapping
