#include "sim/true_motion.hpp"

#include <algorithm>
#include <cmath>

#include "sim/rotations.hpp"

namespace hilt::sim {
namespace {

// 4-point Gauss-Legendre on [-1, 1].
constexpr double kNode[4] = {-0.86113631159405257522, -0.33998104358485626480,
                             0.33998104358485626480, 0.86113631159405257522};
constexpr double kWeight[4] = {0.34785484513745385737, 0.65214515486254614263,
                               0.65214515486254614263, 0.34785484513745385737};

struct GimbalTerms {
  Eigen::Matrix3d C_b_u;
  Eigen::Vector3d w_bu_u;
};

template <class GimbalTrig>
GimbalTerms gimbal_terms(const GimbalModel& g, double t_s, GimbalTrig& trig) {
  const ProfileSample in = g.inner().at(t_s);
  const ProfileSample out = g.outer().at(t_s);
  trig.inner.set(in.angle_deg * kDegToRad);
  trig.outer.set(out.angle_deg * kDegToRad);
  const double ci = trig.inner.cos, si = trig.inner.sin;
  const double co = trig.outer.cos, so = trig.outer.sin;
  GimbalTerms terms;
  // C_b^u = R_z(phi_in) R_y(phi_out), passive matrices of the ICD, multiplied out.
  terms.C_b_u << ci * co, si, -ci * so,  //
      -si * co, ci, si * so,             //
      so, 0.0, co;
  // u turns about b's y by phi_out, then about its own z by phi_in.
  const double rate_out = out.rate_dps * kDegToRad;
  terms.w_bu_u << si * rate_out, ci * rate_out, in.rate_dps * kDegToRad;
  return terms;
}

}  // namespace

TrueMotion::TrueMotion(const TurntableModel& table, const GimbalModel& gimbals, const Site& site)
    : table_(table),
      gimbals_(gimbals),
      gravity_(normal_gravity_mps2(site.lat_deg * kDegToRad, site.height_m)),
      w_ie_n_(sim::w_ie_n(site.lat_deg * kDegToRad)) {}

TrueMotion::TableTerms TrueMotion::table_terms(double t_s) const {
  const Eigen::Matrix3d C_n_b = table_.C_b_n(t_s).transpose();
  return {C_n_b * w_ie_n_ + table_.w_nb_b(t_s), C_n_b.col(2) * gravity_};
}

const TrueMotion::TableTerms& TrueMotion::table_terms_at_rest(double t_s) const {
  const Eigen::Vector3d angles(table_.sample(0, t_s).angle_deg, table_.sample(1, t_s).angle_deg,
                               table_.sample(2, t_s).angle_deg);
  if (angles != rest_angles_deg_) {
    rest_terms_ = table_terms(t_s);
    rest_angles_deg_ = angles;
  }
  return rest_terms_;
}

Eigen::Vector3d TrueMotion::w_iu_u(double t_s) const {
  const GimbalTerms g = gimbal_terms(gimbals_, t_s, trig_);
  return g.C_b_u * table_terms(t_s).w_ib_b + g.w_bu_u;
}

Eigen::Vector3d TrueMotion::f_u(double t_s) const {
  return gimbal_terms(gimbals_, t_s, trig_).C_b_u * table_terms(t_s).f_b;
}

Eigen::Matrix3d TrueMotion::C_b_u(double t_s) const {
  return gimbal_terms(gimbals_, t_s, trig_).C_b_u;
}

Eigen::Matrix3d TrueMotion::C_u_n(double t_s) const {
  return table_.C_b_n(t_s) * C_b_u(t_s).transpose();
}

template <class F>
Eigen::Vector3d TrueMotion::integrate(double t0_s, double t1_s, F&& integrand) const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double a = t0_s;
  while (a < t1_s) {
    const double next =
        std::min(table_.next_breakpoint_after(a), gimbals_.next_breakpoint_after(a));
    const double b = std::min(next, t1_s);
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    for (int i = 0; i < 4; ++i) sum += (kWeight[i] * half) * integrand(mid + half * kNode[i]);
    a = b;
  }
  return sum;
}

Eigen::Vector3d TrueMotion::gyro_increment(double t0_s, double t1_s) const {
  const bool table_at_rest = table_.at_rest_during(t0_s, t1_s);
  if (table_at_rest) {
    const TableTerms& table = table_terms_at_rest(t0_s);
    if (gimbals_.at_rest_during(t0_s, t1_s)) {
      const GimbalTerms g = gimbal_terms(gimbals_, t0_s, trig_);
      return (g.C_b_u * table.w_ib_b) * (t1_s - t0_s);
    }
    return integrate(t0_s, t1_s, [&](double t) {
      const GimbalTerms g = gimbal_terms(gimbals_, t, trig_);
      return Eigen::Vector3d(g.C_b_u * table.w_ib_b + g.w_bu_u);
    });
  }
  return integrate(t0_s, t1_s, [&](double t) { return w_iu_u(t); });
}

Eigen::Vector3d TrueMotion::accel_increment(double t0_s, double t1_s) const {
  const bool table_at_rest = table_.at_rest_during(t0_s, t1_s);
  if (table_at_rest) {
    const TableTerms& table = table_terms_at_rest(t0_s);
    if (gimbals_.at_rest_during(t0_s, t1_s)) {
      return (gimbal_terms(gimbals_, t0_s, trig_).C_b_u * table.f_b) * (t1_s - t0_s);
    }
    return integrate(t0_s, t1_s, [&](double t) {
      return Eigen::Vector3d(gimbal_terms(gimbals_, t, trig_).C_b_u * table.f_b);
    });
  }
  return integrate(t0_s, t1_s, [&](double t) { return f_u(t); });
}

}  // namespace hilt::sim
