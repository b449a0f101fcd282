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
  // strain units the slowest mode has decayed to seen <= 2.9e-12 rad and the energy to 3.9e-24
  // of its start (all cases); 100x that is allowed, so a fiber that relaxes markedly slower
  // (a softer joint, a larger drag) fails here.
  EXPECT_LT(r.max_deviation, 3e-10) << c.name;
  EXPECT_LT(r.energy.back(), 4e-22 * r.energy.front()) << c.name;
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

// Closed form of the bending rate of a two-segment fiber in still fluid (isotropic joint,
// straight at rest, bent in a plane by theta). Each segment has half-length l, axis p_k, centre
// r_k, drag F = -6 pi l [XA pp + YA (I - pp)] v and T = -8 pi l^3 [XC pp + YC (I - pp)] w
// (DESIGN §4.2). Put the joint at the origin, the bend axis along y, p_1 = (c, 0, s),
// p_2 = (c, 0, -s) with c = cos(theta/2), s = sin(theta/2), r_1 = -l p_1, r_2 = l p_2. The
// elastic torque is kappa_b theta y on 1 and -kappa_b theta y on 2 (the deviation is a pure
// rotation theta about y, so K psi = kappa_b theta y exactly, for any theta).
// The shape is symmetric under the mirror x -> -x, so the motion is too: w_2 = -w_1 = -w y, and
// the joint force X (+X on 1 at r_1 + l p_1, -X on 2) is mirror-symmetric: X = (X, 0, 0).
//  - force balance of 1:  v_1 = X [c^2/XA + s^2/YA] x / (6 pi l) in x (plus a z part);
//  - the joint moves along the mirror plane: x . (v_1 + l w_1 x p_1) = 0, with
//    (y x p_1) . x = s, so X [c^2/XA + s^2/YA] / (6 pi l) + l w s = 0;
//  - torque balance of 1 about r_1: -8 pi l^3 YC w + kappa_b theta + l s X = 0.
// Eliminating X: w = kappa_b theta / (l^3 [8 pi YC + 6 pi s^2 / (c^2/XA + s^2/YA)]), and since
// d theta/dt = y . (w_2 - w_1) = -2 w,
//   d theta/dt = -2 kappa_b theta / (l^3 [8 pi YC + 6 pi s^2 / (c^2/XA + s^2/YA)]),
// i.e. the rate kappa_b / (4 pi l^3 YC) as theta -> 0, slowed at finite theta by the drag of the
// segments' centres, which must move for the ends to swing.
// kappa_b is built here from the scene's S_eff (EI = S_eff L^4, kappa_b = EI/(2l), L = 4l) and
// XA, YA, YC from Perrin's friction coefficients of a prolate spheroid (semi-axes l, l/r_e), not
// from Params, so that neither a wrong stiffness nor a wrong resistance function can cancel.
struct TwoSegmentFiber {
  double l, kappa_b, XA, YA, YC;
  double rate(double theta) const {  // -(d theta/dt) / theta
    const double c = std::cos(0.5 * theta), s = std::sin(0.5 * theta);
    return 2.0 * kappa_b /
           (l * l * l * (8.0 * M_PI * YC + 6.0 * M_PI * s * s / (c * c / XA + s * s / YA)));
  }
};

TwoSegmentFiber two_segment_fiber(const ModelSpec& spec) {
  TwoSegmentFiber f{};
  f.l = spec.aspect_ratio / 2.0;                     // b = 1, N_seg = 2
  const double L = 4.0 * f.l;
  f.kappa_b = spec.stiffness * std::pow(L, 4) / (2.0 * f.l);
  const double r_e = 0.7 * spec.aspect_ratio / 2.0;  // the paper's equivalent spheroid
  const double a = 1.0, b = 1.0 / r_e, root = std::sqrt(a * a - b * b);
  const double S = 2.0 / root * std::log((a + root) / b);
  f.XA = 16.0 * M_PI * (a * a - b * b) / ((2.0 * a * a - b * b) * S - 2.0 * a) / (6.0 * M_PI);
  f.YA = 32.0 * M_PI * (a * a - b * b) / ((2.0 * a * a - 3.0 * b * b) * S + 2.0 * a) / (6.0 * M_PI);
  f.YC = (32.0 * M_PI / 3.0) * (std::pow(a, 4) - std::pow(b, 4)) /
         ((2.0 * a * a - b * b) * S - 2.0 * a) / (8.0 * M_PI);
  return f;
}

ModelSpec two_segment_spec(Bending bending) {
  ModelSpec spec = test::single_fiber_spec();
  spec.segments = 2;
  spec.aspect_ratio = 30.0;  // l = 15, r_e = 10.5: the paper's segments
  spec.stiffness = 0.05;
  spec.theta_eq = 0.0;
  spec.phi_eq = 0.0;
  spec.shear_rate = 0.0;
  spec.bending = bending;
  spec.dt = 1e-4;
  return spec;
}

// The fiber bent by theta_0 about body e2 of its first segment, in a general orientation.
State bent_two_segment_fiber(const ModelSpec& spec, double theta_0) {
  ModelSpec bent = spec;
  bent.theta_eq = theta_0;
  const Params P = make_params(bent);
  State s;
  s.segments_per_fiber = 2;
  append_equilibrium_fiber(P, Vec3::Constant(P.box_side / 2),
                           Quat(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized())), s);
  return s;
}

double bend_angle(const State& s) {
  return joint_deviation(s.q[0], s.q[1], Quat::Identity()).norm();
}

TEST(RelaxationRate, BentTwoSegmentFiberBendsBackAtTheClosedFormRate) {
  // Explicit torques: the velocities of one evaluation are the closed form's instantaneous
  // rate, with no time-step error. Implicit torques: the joint torque is taken at the end of
  // the step (linearly implicit Euler, constraints.h), which for this one-mode motion divides
  // the rate by 1 + k dt exactly. Seen: <= 2.4e-13 relative in both (round-off of the solve, at
  // the largest angle); 3e-11 is allowed. A stiffness or YC off by 1e-3 shows.
  for (const Bending bending : {Bending::explicit_, Bending::implicit}) {
    const ModelSpec spec = two_segment_spec(bending);
    const TwoSegmentFiber f = two_segment_fiber(spec);
    for (const double theta_0 : {0.05, 0.6, 1.5}) {
      Simulation sim(make_params(spec), bent_two_segment_fiber(spec, theta_0));
      sim.evaluate();
      const Vec3 axis_e2 = sim.state().q[0] * Vec3::UnitY();  // the bend axis
      const double dtheta_dt =
          axis_e2.dot(sim.velocities()[1].tail<3>() - sim.velocities()[0].tail<3>());
      const double theta = bend_angle(sim.state());
      ASSERT_NEAR(theta, theta_0, 1e-12);
      const double k = f.rate(theta);
      const bool implicit = bending == Bending::implicit;
      const double expected = implicit ? k / (1.0 + k * spec.dt) : k;
      EXPECT_REL_NEAR(-dtheta_dt / theta, expected, 3e-11)
          << "theta_0 " << theta_0 << (implicit ? ", implicit" : ", explicit");
    }
  }
}

TEST(RelaxationRate, BentTwoSegmentFiberFollowsTheClosedFormInTime) {
  // theta(t) from d theta/dt = -rate(theta) theta (RK4 with 100 substeps per simulation step,
  // error ~1e-16) against the simulation to t = 1 (about 3.5 decay times, rate 3.4–3.9 per
  // strain). Each step of the simulation is first order in k dt = 4e-4: the integrated error
  // is ~(k dt / 2) k t = 7e-4 relative at the end. Seen: 7.2e-4 (explicit torques, forward
  // Euler: decays faster) and 7.7e-4 (implicit: slower); 5e-2 is allowed, while a stiffness
  // 1.5x too large moves theta(1) by a factor 7, and a YC off by 10 % by 40 %.
  for (const Bending bending : {Bending::explicit_, Bending::implicit}) {
    const ModelSpec spec = two_segment_spec(bending);
    const TwoSegmentFiber f = two_segment_fiber(spec);
    const double theta_0 = 0.6, t_end = 1.0;
    Simulation sim(make_params(spec), bent_two_segment_fiber(spec, theta_0));
    double theta = theta_0;
    const int substeps = 100;
    const double h = spec.dt / substeps;
    auto d = [&](double x) { return -f.rate(x) * x; };
    while (sim.state().strain < t_end - 0.5 * spec.dt) {
      sim.step();
      for (int k = 0; k < substeps; ++k) {
        const double k1 = d(theta), k2 = d(theta + 0.5 * h * k1), k3 = d(theta + 0.5 * h * k2),
                     k4 = d(theta + h * k3);
        theta += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
    }
    EXPECT_LT(theta, 0.05 * theta_0);  // it has relaxed, so the rate was tested, not the start
    EXPECT_REL_NEAR(bend_angle(sim.state()), theta, 5e-2)
        << (bending == Bending::implicit ? "implicit" : "explicit");
  }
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
