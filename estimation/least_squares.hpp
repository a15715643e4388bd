#pragma once
// Small dense least-squares helpers shared by the estimators (Eigen).
#include <Eigen/Dense>

namespace hilt::estimation {

struct NormalSolution {
  Eigen::VectorXd beta;
  Eigen::MatrixXd covariance;  // (X^T W X)^+ : unit-variance weights, not scaled by chi^2
  int rank = 0;
};

// Solves the normal equations N beta = b through a pseudo-inverse of N scaled to unit diagonal,
// so nuisance columns that are collinear (a rest window without inner rotation) do not break the
// solve; parameters with a zero diagonal stay at 0 with variance 0.
NormalSolution solve_normal(const Eigen::MatrixXd& normal, const Eigen::VectorXd& rhs);

// Probability that a chi-square variable with `dof` degrees of freedom exceeds `chi2`.
double chi2_survival(double chi2, int dof);

}  // namespace hilt::estimation
