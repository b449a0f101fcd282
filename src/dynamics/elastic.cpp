#include "dynamics/elastic.h"

#include "model/fiber_geometry.h"

namespace flocsim {

Vec3 joint_stiffness(const Params& P, const FiberClass& c) {
  const double hard = P.spec.joint == JointType::pin ? 0.0 : c.kappa_hard;
  return Vec3(hard, c.kappa_b, c.kappa_t);
}

Vec3 joint_stiffness(const Params& P) {
  Vec3 K = Vec3::Zero();
  for (const FiberClass& c : P.classes) K = K.cwiseMax(joint_stiffness(P, c));
  return K;
}

void add_bending_torques(const Params& P, const State& s, std::vector<Vec3>& torque) {
  for (int f = 0; f < s.fibers(); ++f) {
    const FiberClass& c = P.fiber(f);
    const Quat q_eq = equilibrium_rotation(c.theta_eq, c.phi_eq);
    const Vec3 K = joint_stiffness(P, c);
    for (int i = s.first_segment(f); i + 1 < s.end_segment(f); ++i) {
      const Vec3 psi = joint_deviation(s.q[i], s.q[i + 1], q_eq);
      const Vec3 Y = s.q[i + 1] * K.cwiseProduct(psi);
      torque[i] += Y;
      torque[i + 1] -= Y;
    }
  }
}

double bending_energy(const Params& P, const State& s) {
  double U = 0.0;
  for (int f = 0; f < s.fibers(); ++f) {
    const FiberClass& c = P.fiber(f);
    const Quat q_eq = equilibrium_rotation(c.theta_eq, c.phi_eq);
    const Vec3 K = joint_stiffness(P, c);
    for (int i = s.first_segment(f); i + 1 < s.end_segment(f); ++i) {
      const Vec3 psi = joint_deviation(s.q[i], s.q[i + 1], q_eq);
      U += 0.5 * psi.dot(K.cwiseProduct(psi));
    }
  }
  return U;
}

}  // namespace flocsim
