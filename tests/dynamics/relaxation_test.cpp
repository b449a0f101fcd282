// Fibers bent away from equilibrium relax back in quiescent fluid (no flow).
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "dynamics/elastic.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"
#include "test_util.h"

namespace flocsim {
namespace {

struct Case {
  const char* name;
  double theta_eq, phi_eq;     // equilibrium shape
  double theta_0, phi_0;       // initial shape (built the same way, so pin joints start valid)
  double hard_ratio;           // (S_eff)_hard / (S_eff)_easy; 0 = isotropic
  JointType joint;
};

struct Relaxation {
  std::vector<double> time, energy;
  double max_deviation = 0.0;  // largest |psi| at the end [rad]
};

Relaxation relax(const Case& c, double stiffness, double t_end,
                 Bending bending = Bending::implicit, double dt = 2e-4) {
  ModelSpec spec = test::single_fiber_spec();
  spec.bending = bending;
  spec.shear_rate = 0.0;
  spec.stiffness = stiffness;
  spec.stiffness_hard = c.hard_ratio * stiffness;
  spec.joint = c.joint;
  spec.theta_eq = c.theta_eq;
  spec.phi_eq = c.phi_eq;
  // Explicit torques: the twist mode (rate ~ 2 kappa_t/(8 pi l^3 XC) ~ 4e3 at S_eff = 0.05)
  // limits the step to ~5e-4.
  spec.dt = dt;
  const Params P = make_params(spec);

  ModelSpec initial_spec = spec;
  initial_spec.theta_eq = c.theta_0;
  initial_spec.phi_eq = c.phi_0;
  State s;
  s.segments_per_fiber = P.N_seg;
  append_equilibrium_fiber(make_params(initial_spec), Vec3::Constant(P.box_side / 2),
                           Quat(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized())), s);
  Simulation sim(P, s);
  Relaxation out;
  while (sim.state().strain < t_end) {
    out.time.push_back(sim.state().strain);
    out.energy.push_back(bending_energy(P, sim.state()));
    sim.step();
  }
  const Quat q_eq = equilibrium_rotation(c.theta_eq, c.phi_eq);
  for (int i = 0; i + 1 < P.N_seg; ++i)
    out.max_deviation = std::max(
        out.max_deviation, joint_deviation(sim.state().q[i], sim.state().q[i + 1], q_eq).norm());
  return out;
}

// Time at which the energy first falls below `fraction` of its initial value.
double decay_time(const Relaxation& r, double fraction) {
  for (std::size_t k = 0; k < r.energy.size(); ++k)
    if (r.energy[k] < fraction * r.energy[0]) return r.time[k];
  return NAN;
}

class Relax : public ::testing::TestWithParam<std::tuple<Case, Bending>> {};

TEST_P(Relax, ReturnsToEquilibriumWithFallingEnergy) {
  const auto [c, bending] = GetParam();
  const Relaxation r = relax(c, 0.05, 6.0, bending);
  ASSERT_GT(r.energy.front(), 0.0);
  for (std::size_t k = 1; k < r.energy.size(); ++k)
    ASSERT_LE(r.energy[k], r.energy[k - 1] * (1.0 + 1e-12) + 1e-15 * r.energy[0])  // round-off floor
        << c.name << " at t " << r.time[k];
  // Relaxation is exponential with rates of order kappa_b/(8 pi l^3 YC) ~ 10/strain: after 6
  // strain units the slowest mode has decayed by far more than the 1e-4 rad we require.
  EXPECT_LT(r.max_deviation, 1e-4) << c.name;
  EXPECT_LT(r.energy.back(), 1e-8 * r.energy.front()) << c.name;
}

TEST_P(Relax, DecayTimeScalesAsOneOverStiffness) {
  // Inertialess dynamics with loads proportional to S_eff: the trajectory in S_eff t is the same
  // for every S_eff. The time step and the drift correction break this only at O(dt rate):
  // 2% covers it at these settings.
  const auto [c, bending] = GetParam();
  const double t1 = decay_time(relax(c, 0.05, 3.0, bending), 0.01);
  const double t2 = decay_time(relax(c, 0.025, 6.0, bending), 0.01);
  ASSERT_TRUE(std::isfinite(t1) && std::isfinite(t2)) << c.name;
  EXPECT_REL_NEAR(t2 / t1, 2.0, 0.02) << c.name;
}

const Case kCases[] = {Case{"u_shape", 0.6, 0.0, 0.0, 0.0, 0.0, JointType::ball},
                       Case{"non_planar", 0.8, 0.7, 0.2, -0.3, 0.0, JointType::ball},
                       Case{"anisotropic", 0.8, 0.7, 0.2, -0.3, 2.0, JointType::ball},
                       Case{"pin", 0.6, 0.0, 0.1, 0.3, 0.0, JointType::pin}};

INSTANTIATE_TEST_SUITE_P(
    Shapes, Relax,
    ::testing::Combine(::testing::ValuesIn(kCases),
                       ::testing::Values(Bending::implicit, Bending::explicit_)),
    [](const ::testing::TestParamInfo<std::tuple<Case, Bending>>& p) {
      return std::string(std::get<0>(p.param).name) +
             (std::get<1>(p.param) == Bending::implicit ? "_implicit" : "_explicit");
    });

TEST(Relax, ImplicitTorquesRelaxAStiffFiberAtFifteenTimesTheExplicitStep) {
  // S_eff = 4: the explicit torques are unstable above gammadot dt = 6.7e-6 (bench/README.md).
  // With the implicit rows at 1e-4 the fiber relaxes with monotonically falling energy, and by
  // the scaling of the test above its decay time is 0.05/4 of the S_eff = 0.05 one. Implicit
  // Euler decays a mode of rate k as ln(1 + k dt)/dt, slower by ~k dt/2: the slow bending modes
  // (k ~ 10 S_eff/0.05 ~ 800 per strain) give 4%, so 6% is allowed; the fast twist mode
  // (k dt ~ 30) is damped within a step, as backward Euler does.
  const Case c = kCases[1];
  const Relaxation stiff = relax(c, 4.0, 0.05, Bending::implicit, 1e-4);
  for (std::size_t k = 1; k < stiff.energy.size(); ++k)
    ASSERT_LE(stiff.energy[k], stiff.energy[k - 1] * (1.0 + 1e-12) + 1e-15 * stiff.energy[0])
        << "at t " << stiff.time[k];
  const double t_stiff = decay_time(stiff, 0.01);
  const double t_ref = decay_time(relax(c, 0.05, 3.0, Bending::explicit_), 0.01);
  ASSERT_TRUE(std::isfinite(t_stiff) && std::isfinite(t_ref));
  EXPECT_REL_NEAR(t_stiff / (t_ref * 0.05 / 4.0), 1.0, 0.06);
}

TEST(Anisotropic, BendsMoreEasilyAboutE2) {
  // The same deviation angle about the body e1 and e2 axes of a joint stores energy in the
  // ratio kappa_hard / kappa_easy (exact: U = psi^T K psi / 2).
  ModelSpec spec = test::single_fiber_spec();
  spec.segments = 2;
  spec.theta_eq = spec.phi_eq = 0.0;
  spec.stiffness_hard = 0.25;
  const Params P = make_params(spec);
  auto energy_of_bend = [&](const Vec3& body_axis) {
    State s;
    s.segments_per_fiber = 2;
    append_equilibrium_fiber(P, Vec3::Zero(), Quat::Identity(), s);
    s.q[1] = s.q[1] * Quat(Eigen::AngleAxisd(0.1, body_axis));
    return bending_energy(P, s);
  };
  const double U_e1 = energy_of_bend(Vec3::UnitX()), U_e2 = energy_of_bend(Vec3::UnitY());
  EXPECT_LT(U_e2, U_e1);
  EXPECT_REL_NEAR(U_e1 / U_e2, P.kappa_hard / P.kappa_b, 1e-12);
}

}  // namespace
}  // namespace flocsim
