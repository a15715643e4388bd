#pragma once
// The true kinematics of the IMU frame u: the site (earth rate, normal gravity), the turntable
// (body b in ENU n) and the unit's gimbals (u in b, C_b^u of ICD RINS-SER-1), evaluated
// analytically at any time, and the exact sensor increments over an interval:
//   gyro:          integral of w_iu_u(t) dt = C_b^u (C_n^b w_ie_n + w_nb_b) + w_bu_u
//   accelerometer: integral of f_u(t) dt,   f_u = C_b^u C_n^b (0, 0, g)
// The IMU sits at the centre of rotation (no lever arm), the site is fixed on the earth.
// Each interval is split at the profiles' breakpoints (where an acceleration changes) and each
// smooth piece is integrated by 4-point Gauss-Legendre, so the result does not depend on a
// sub-step and is exact to rounding for the motions of a scheme.
#include <Eigen/Core>
#include <array>
#include <cmath>

#include "sim/gimbal_model.hpp"
#include "sim/rotations.hpp"
#include "sim/site.hpp"
#include "sim/turntable_model.hpp"

namespace hilt::sim {

class TrueMotion {
 public:
  TrueMotion(const TurntableModel& table, const GimbalModel& gimbals, const Site& site);

  Eigen::Vector3d w_iu_u(double t_s) const;  // rad/s
  Eigen::Vector3d f_u(double t_s) const;     // m/s^2
  Eigen::Matrix3d C_u_n(double t_s) const;
  Eigen::Matrix3d C_b_u(double t_s) const;  // from the true gimbal angles

  Eigen::Vector3d gyro_increment(double t0_s, double t1_s) const;   // rad
  Eigen::Vector3d accel_increment(double t0_s, double t1_s) const;  // m/s

  double gravity_mps2() const noexcept { return gravity_; }
  const Eigen::Vector3d& w_ie_n() const noexcept { return w_ie_n_; }

 private:
  struct TableTerms {
    Eigen::Vector3d w_ib_b;  // C_n^b w_ie_n + w_nb_b
    Eigen::Vector3d f_b;     // C_n^b (0, 0, g)
  };
  TableTerms table_terms(double t_s) const;
  // The segments of the five axes at one instant (the table's outer, middle and inner, the
  // gimbals' inner and outer) and the first time one of them ends: the motion is smooth until
  // then. Looked up once per integration piece, not at every node.
  struct Spans {
    std::array<AxisProfile::Span, 3> table;
    AxisProfile::Span inner, outer;
    double end_s;
  };
  Spans spans_at(double t_s) const noexcept;
  bool table_at_rest_during(const Spans& at_t0, double t0_s, double t1_s) const noexcept;
  bool gimbals_at_rest_during(const Spans& at_t0, double t0_s, double t1_s) const noexcept;
  // The table terms of a table at rest, cached while its three angles stay the same.
  const TableTerms& table_terms_at_rest(const Spans& at_t, double t_s) const;
  // Gauss-Legendre over each smooth piece of [t0_s, t1_s]; integrand(spans, t) with the spans of
  // the piece that holds t.
  template <class F>
  Eigen::Vector3d integrate(double t0_s, double t1_s, const Spans& at_t0, F&& integrand) const;

  const TurntableModel& table_;
  const GimbalModel& gimbals_;
  double gravity_;
  Eigen::Vector3d w_ie_n_;
  mutable TableTerms rest_terms_{};
  mutable Eigen::Vector3d rest_angles_deg_{NAN, NAN, NAN};
  // The gimbals' last angles' sine and cosine (the outer one stays through every inner pass).
  struct GimbalTrig {
    CachedSinCos inner, outer;
  };
  mutable GimbalTrig trig_;
};

}  // namespace hilt::sim
