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

// The gimbal terms at t_s from the piece's segments (TrueMotion::Spans at or before t_s).
template <class Spans, class GimbalTrig>
GimbalTerms gimbal_terms(const Spans& piece, double t_s, GimbalTrig& trig) {
  const ProfileSample in = AxisProfile::sample(*piece.inner.segment, t_s);
  const ProfileSample out = AxisProfile::sample(*piece.outer.segment, t_s);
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

TrueMotion::Spans TrueMotion::spans_at(double t_s) const noexcept {
  Spans s{{table_.profile(0).span_at(t_s), table_.profile(1).span_at(t_s),
           table_.profile(2).span_at(t_s)},
          gimbals_.inner().span_at(t_s),
          gimbals_.outer().span_at(t_s),
          0.0};
  s.end_s = std::min(
      {s.table[0].end_s, s.table[1].end_s, s.table[2].end_s, s.inner.end_s, s.outer.end_s});
  return s;
}

bool TrueMotion::table_at_rest_during(const Spans& at_t0, double t0_s, double t1_s) const noexcept {
  for (int k = 0; k < TurntableModel::kAxes; ++k) {
    if (!table_.profile(k).at_rest_during(at_t0.table[k], t0_s, t1_s)) return false;
  }
  return true;
}

bool TrueMotion::gimbals_at_rest_during(const Spans& at_t0, double t0_s,
                                        double t1_s) const noexcept {
  return gimbals_.inner().at_rest_during(at_t0.inner, t0_s, t1_s) &&
         gimbals_.outer().at_rest_during(at_t0.outer, t0_s, t1_s);
}

const TrueMotion::TableTerms& TrueMotion::table_terms_at_rest(const Spans& at_t, double t_s) const {
  const Eigen::Vector3d angles(AxisProfile::sample(*at_t.table[0].segment, t_s).angle_deg,
                               AxisProfile::sample(*at_t.table[1].segment, t_s).angle_deg,
                               AxisProfile::sample(*at_t.table[2].segment, t_s).angle_deg);
  if (angles != rest_angles_deg_) {
    rest_terms_ = table_terms(t_s);
    rest_angles_deg_ = angles;
  }
  return rest_terms_;
}

Eigen::Vector3d TrueMotion::w_iu_u(double t_s) const {
  const Spans s = spans_at(t_s);
  const GimbalTerms g = gimbal_terms(s, t_s, trig_);
  return g.C_b_u * table_terms(t_s).w_ib_b + g.w_bu_u;
}

Eigen::Vector3d TrueMotion::f_u(double t_s) const {
  const Spans s = spans_at(t_s);
  return gimbal_terms(s, t_s, trig_).C_b_u * table_terms(t_s).f_b;
}

Eigen::Matrix3d TrueMotion::C_b_u(double t_s) const {
  const Spans s = spans_at(t_s);
  return gimbal_terms(s, t_s, trig_).C_b_u;
}

Eigen::Matrix3d TrueMotion::C_u_n(double t_s) const {
  return table_.C_b_n(t_s) * C_b_u(t_s).transpose();
}

template <class F>
Eigen::Vector3d TrueMotion::integrate(double t0_s, double t1_s, const Spans& at_t0,
                                      F&& integrand) const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Spans piece = at_t0;
  double a = t0_s;
  while (a < t1_s) {
    if (a != t0_s) piece = spans_at(a);
    const double b = std::min(piece.end_s, t1_s);
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    for (int i = 0; i < 4; ++i)
      sum += (kWeight[i] * half) * integrand(piece, mid + half * kNode[i]);
    a = b;
  }
  return sum;
}

Eigen::Vector3d TrueMotion::gyro_increment(double t0_s, double t1_s) const {
  const Spans at_t0 = spans_at(t0_s);
  if (table_at_rest_during(at_t0, t0_s, t1_s)) {
    const TableTerms& table = table_terms_at_rest(at_t0, t0_s);
    if (gimbals_at_rest_during(at_t0, t0_s, t1_s)) {
      const GimbalTerms g = gimbal_terms(at_t0, t0_s, trig_);
      return (g.C_b_u * table.w_ib_b) * (t1_s - t0_s);
    }
    return integrate(t0_s, t1_s, at_t0, [&](const Spans& s, double t) {
      const GimbalTerms g = gimbal_terms(s, t, trig_);
      return Eigen::Vector3d(g.C_b_u * table.w_ib_b + g.w_bu_u);
    });
  }
  return integrate(t0_s, t1_s, at_t0, [&](const Spans& s, double t) {
    const GimbalTerms g = gimbal_terms(s, t, trig_);
    return Eigen::Vector3d(g.C_b_u * table_terms(t).w_ib_b + g.w_bu_u);
  });
}

Eigen::Vector3d TrueMotion::accel_increment(double t0_s, double t1_s) const {
  const Spans at_t0 = spans_at(t0_s);
  if (table_at_rest_during(at_t0, t0_s, t1_s)) {
    const TableTerms& table = table_terms_at_rest(at_t0, t0_s);
    if (gimbals_at_rest_during(at_t0, t0_s, t1_s)) {
      return (gimbal_terms(at_t0, t0_s, trig_).C_b_u * table.f_b) * (t1_s - t0_s);
    }
    return integrate(t0_s, t1_s, at_t0, [&](const Spans& s, double t) {
      return Eigen::Vector3d(gimbal_terms(s, t, trig_).C_b_u * table.f_b);
    });
  }
  return integrate(t0_s, t1_s, at_t0, [&](const Spans& s, double t) {
    return Eigen::Vector3d(gimbal_terms(s, t, trig_).C_b_u * table_terms(t).f_b);
  });
}

}  // namespace hilt::sim
