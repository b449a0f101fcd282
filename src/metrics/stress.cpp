#include "metrics/stress.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "dynamics/hydrodynamics.h"

namespace flocsim {

namespace {

// sym(a b^T)
Mat3 sym_outer(const Vec3& a, const Vec3& b) {
  return 0.5 * (a * b.transpose() + b * a.transpose());
}

// E_inf of simple shear per unit shear rate: E_xz = E_zx = 1/2.
Mat3 shear_strain_rate() {
  Mat3 E = Mat3::Zero();
  E(0, 2) = E(2, 0) = 0.5;
  return E;
}

// Taylor series in x = e^2 of the closed forms divided by their leading power of e. With
// Lg = 2 sum_k e^(2k+1)/(2k+1), the coefficient of e^(2m+1) of each combination is (m >= 2):
//   (3 - e^2) Lg - 6e                       8 (m-1)/(4m^2-1)                 [e^5 (8/15) + ...]
//   -2e + (1 + e^2) Lg                      8 m/(4m^2-1)           (m >= 1)  [e^3 (8/3) + ...]
//   2e(1 - 2e^2) - (1 - e^2) Lg             4/(4m^2-1), and -8/3 at m = 1    [e^3 (-8/3) + ...]
//   2e(2e^2 - 3) + 3(1 - e^2) Lg            -12/(4m^2-1)                     [e^5 (-4/5) + ...]
//   3(1 - e^2)^2 Lg - 2e(3 - 5e^2)          48/((2m+1)(2m-1)(2m-3))          [e^5 (16/5) + ...]
// Terms fall as x^m <= 4^-m; 40 terms reach 1e-24.
StressletFunctions series_stresslet_functions(double x) {
  double sXM = 0.0, sD = 8.0 / 3.0, sN = -8.0 / 3.0, sY = 0.0, sZ = 0.0;
  double xk = 1.0;  // x^(m-2)
  for (int m = 2; m < 42; ++m) {
    const double q = 4.0 * m * m - 1.0;
    sXM += 8.0 * (m - 1) / q * xk;
    sD += 8.0 * m / q * xk * x;
    sN += 4.0 / q * xk * x;
    sY += -12.0 / q * xk;
    sZ += 48.0 / ((2.0 * m + 1.0) * (2.0 * m - 1.0) * (2.0 * m - 3.0)) * xk;
    xk *= x;
  }
  return {(8.0 / 15.0) / sXM, 0.8 * sN / (sY * sD), (16.0 / 5.0) * (1.0 - x) / sZ};
}

}  // namespace

StressletFunctions spheroid_stresslet_functions(double r_e) {
  if (!(r_e >= 1.0) || !std::isfinite(r_e))
    throw std::invalid_argument(fmt::format("stresslet functions: r_e = {} must be >= 1", r_e));
  const double om = 1.0 / (r_e * r_e);               // 1 - e^2
  const double e2 = (r_e - 1.0) * (r_e + 1.0) * om;  // e^2 without cancellation near r_e = 1
  if (e2 < 0.25) return series_stresslet_functions(e2);
  const double e = std::sqrt(e2), e5 = e2 * e2 * e;
  const double Lg = 2.0 * std::acosh(r_e);  // ln((1+e)/(1-e)) without forming 1 - e
  StressletFunctions f{};
  f.XM = (8.0 / 15.0) * e5 / ((3.0 - e2) * Lg - 6.0 * e);
  f.YM = 0.8 * e5 * (2.0 * e * (1.0 - 2.0 * e2) - om * Lg) /
         ((2.0 * e * (2.0 * e2 - 3.0) + 3.0 * om * Lg) * (-2.0 * e + (1.0 + e2) * Lg));
  f.ZM = (16.0 / 5.0) * e5 * om / (3.0 * om * om * Lg - 2.0 * e * (3.0 - 5.0 * e2));
  return f;
}

Mat3 segment_stresslet(const Params& P, const StressletFunctions& M, const Vec3& p, const Vec3& w) {
  const double g = P.spec.shear_rate;
  const Mat3 E = g * shear_strain_rate();
  const Vec3 Ep = E * p;
  const double pEp = p.dot(Ep);
  const Mat3 I = Mat3::Identity();
  const Mat3 pp = p * p.transpose();
  const Mat3 pEp_sym = p * Ep.transpose() + Ep * p.transpose();
  const Mat3 d0E = 1.5 * (pp - I / 3.0) * pEp;
  const Mat3 d1E = pEp_sym - 2.0 * pEp * pp;
  const Mat3 d2E = E + 0.5 * (I + pp) * pEp - pEp_sym;
  const double a3 = P.l * P.l * P.l;
  const Vec3 D = g * shear_vorticity() - w;
  return (20.0 / 3.0) * M_PI * a3 * (M.XM * d0E + M.YM * d1E + M.ZM * d2E) +
         8.0 * M_PI * a3 * P.res.YH * sym_outer(D.cross(p), p);
}

Mat3 segment_stresslet(const Params& P, const Vec3& p, const Vec3& w) {
  return segment_stresslet(P, spheroid_stresslet_functions(P.r_e), p, w);
}

Mat3 free_segment_stresslet(const Params& P, const Vec3& p) {
  return segment_stresslet(P, p, free_segment_velocity(P, Vec3::Zero(), p).tail<3>());
}

ParticleStress particle_stress_terms(const Params& P, const State& s,
                                     std::span<const Vec6> velocities,
                                     std::span<const ConstraintRow> rows,
                                     std::span<const double> multipliers,
                                     std::span<const Contact> contacts) {
  const int n = s.segments();
  const std::size_t joint_rows =
      static_cast<std::size_t>(rows_per_joint(P)) * (s.segments() - s.fibers());
  if (velocities.size() != static_cast<std::size_t>(n) || multipliers.size() != rows.size() ||
      rows.size() < joint_rows)
    throw std::invalid_argument(fmt::format(
        "particle stress: {} segments, {} velocities, {} rows ({} joint rows expected), {} "
        "multipliers; evaluate the state first",
        n, velocities.size(), rows.size(), joint_rows, multipliers.size()));

  ParticleStress out;
  const StressletFunctions M = spheroid_stresslet_functions(P.r_e);
  for (int i = 0; i < n; ++i)
    out.stresslet += segment_stresslet(P, M, axis(s.q[i]), velocities[i].tail<3>());

  // Joint rows: lambda J.head is the point force on each segment, applied at its joint end.
  for (std::size_t r = 0; r < joint_rows; ++r) {
    const ConstraintRow& row = rows[r];
    if (row.seg_b != row.seg_a + 1 || s.fiber_of(row.seg_a) != s.fiber_of(row.seg_b))
      throw std::invalid_argument(
          fmt::format("particle stress: row {} couples segments {} and {}, not a joint", r,
                      row.seg_a, row.seg_b));
    const double lambda = multipliers[r];
    const Vec3 G_a = P.l * axis(s.q[row.seg_a]), G_b = -P.l * axis(s.q[row.seg_b]);
    out.joint +=
        sym_outer(G_a, lambda * row.J_a.head<3>()) + sym_outer(G_b, lambda * row.J_b.head<3>());
  }

  // Contacts: F on a at G_a, -F on b at G_b (b's image): sym((G_a - G_b) F^T).
  for (const Contact& c : contacts) {
    const Vec3 arm = c.G_a - c.G_b;
    out.contact += sym_outer(arm, -c.F_N * c.n);
    out.friction += sym_outer(arm, c.friction);
  }

  const double inv_V = 1.0 / (P.box_side * P.box_side * P.box_side);
  out.stresslet *= inv_V;
  out.joint *= inv_V;
  out.contact *= inv_V;
  out.friction *= inv_V;
  return out;
}

ParticleStress particle_stress_terms(const Simulation& sim) {
  return particle_stress_terms(sim.params(), sim.state(), sim.velocities(), sim.rows(),
                               sim.multipliers(), sim.contacts());
}

Mat3 particle_stress(const Simulation& sim) {
  return particle_stress_terms(sim).total();
}

}  // namespace flocsim
