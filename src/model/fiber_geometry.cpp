#include "model/fiber_geometry.h"

#include <algorithm>
#include <cmath>

namespace flocsim {

Quat equilibrium_rotation(double theta_eq, double phi_eq) {
  return Quat(Eigen::AngleAxisd(theta_eq, Vec3::UnitY())) *
         Quat(Eigen::AngleAxisd(phi_eq, Vec3::UnitZ()));
}

void append_equilibrium_fiber(const Params& P, const FiberClass& c, const Vec3& center,
                              const Quat& q0, State& s) {
  const Quat q_eq = equilibrium_rotation(c.theta_eq, c.phi_eq);
  const int first = s.segments(), n = c.N_seg;
  Quat q = q0.normalized();
  Vec3 r = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      const Vec3 joint = r + P.l * axis(q);
      q = (q * q_eq).normalized();
      r = joint + P.l * axis(q);
    }
    s.r.push_back(r);
    s.q.push_back(q);
  }
  Vec3 com = Vec3::Zero();
  for (int i = 0; i < n; ++i) com += s.r[first + i];
  com /= n;
  for (int i = 0; i < n; ++i) s.r[first + i] += center - com;
}

void append_equilibrium_fiber(const Params& P, const Vec3& center, const Quat& q0, State& s) {
  append_equilibrium_fiber(P, P.classes.front(), center, q0, s);
}

Vec3 rotation_vector(const Quat& q_in) {
  Quat q = q_in;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the shorter of the two equivalent rotations
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();  // angle ~ 2 s to O(s^3)
  return (2.0 * std::atan2(s, q.w()) / s) * q.vec();
}

Vec3 joint_deviation(const Quat& q_i, const Quat& q_next, const Quat& q_eq) {
  return rotation_vector(q_eq.conjugate() * q_i.conjugate() * q_next);
}

double max_joint_gap(const Params& P, const State& s) {
  double gap = 0.0;
  for (int f = 0; f < s.fibers(); ++f) {
    for (int i = s.first_segment(f); i + 1 < s.end_segment(f); ++i) {
      const Vec3 g = s.r[i] + P.l * axis(s.q[i]) - s.r[i + 1] + P.l * axis(s.q[i + 1]);
      gap = std::max(gap, g.norm());
    }
  }
  return gap;
}

}  // namespace flocsim
