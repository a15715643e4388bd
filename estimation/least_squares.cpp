#include "estimation/least_squares.hpp"

#include <boost/math/special_functions/gamma.hpp>
#include <cmath>

namespace hilt::estimation {

NormalSolution solve_normal(const Eigen::MatrixXd& normal, const Eigen::VectorXd& rhs) {
  const Eigen::Index p = normal.rows();
  NormalSolution out;
  out.beta = Eigen::VectorXd::Zero(p);
  out.covariance = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd scale(p);
  for (Eigen::Index i = 0; i < p; ++i) {
    const double d = normal(i, i);
    scale(i) = d > 0 && std::isfinite(d) ? 1.0 / std::sqrt(d) : 0.0;
  }
  const Eigen::MatrixXd scaled = scale.asDiagonal() * normal * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const Eigen::VectorXd& values = eig.eigenvalues();
  const double largest = values.size() > 0 ? values.maxCoeff() : 0.0;
  Eigen::VectorXd inverse_values = Eigen::VectorXd::Zero(p);
  for (Eigen::Index i = 0; i < p; ++i) {
    if (values(i) > 1e-12 * largest && values(i) > 0) {
      inverse_values(i) = 1.0 / values(i);
      ++out.rank;
    }
  }
  const Eigen::MatrixXd pinv =
      eig.eigenvectors() * inverse_values.asDiagonal() * eig.eigenvectors().transpose();
  out.covariance = scale.asDiagonal() * pinv * scale.asDiagonal();
  out.beta = out.covariance * rhs;
  return out;
}

double chi2_survival(double chi2, int dof) {
  if (dof <= 0) return 1.0;
  if (!(chi2 > 0)) return 1.0;
  return boost::math::gamma_q(0.5 * dof, 0.5 * chi2);
}

}  // namespace hilt::estimation
