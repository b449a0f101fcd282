#include "dynamics/elastic.h"

#include "model/fiber_geometry.h"

namespace flocsim {

Vec3 joint_stiffness(const Params& P) {
  const double hard = P.spec.joint == JointType::pin ? 0.0 : P.kappa_hard;
  return Vec3(hard, P.kappa_b, P.kappa_t);
}

void add_bending_torques(const Params& P, const State& s, std::vector<Vec3>& torque) {
  const Quat q_eq = equilibrium_rotation(P.spec.theta_eq, P.spec.phi_eq);
  const Vec3 K = joint_stiffness(P);
  for (int f = 0; f < s.fibers(); ++f) {
    const int first = s.first_segment(f);
    for (int i = first; i + 1 < first + s.segments_per_fiber; ++i) {
      const Vec3 psi = joint_deviation(s.q[i], s.q[i + 1], q_eq);
      const Vec3 Y = s.q[i + 1] * K.cwiseProduct(psi);
      torque[i] += Y;
      torque[i + 1] -= Y;
    }
  }
}

double bending_energy(const Params& P, const State& s) {
  const Quat q_eq = equilibrium_rotation(P.spec.theta_eq, P.spec.phi_eq);
  const Vec3 K = joint_stiffness(P);
  double U = 0.0;
  for (int f = 0; f < s.fibers(); ++f) {
    const int first = s.first_segment(f);
    for (int i = first; i + 1 < first + s.segments_per_fiber; ++i) {
      const Vec3 psi = joint_deviation(s.q[i], s.q[i + 1], q_eq);
      U += 0.5 * psi.dot(K.cwiseProduct(psi));
    }
  }
  return U;
}

}  // namespace flocsim
