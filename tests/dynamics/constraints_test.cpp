// Joint constraints: inextensibility over long shear runs, load balance on every segment,
// Newton's third law at the joints, and the pin hinge of Eq. 4.
#include <cmath>

#include <gtest/gtest.h>

#include "dynamics/hydrodynamics.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"
#include "test_util.h"

namespace flocsim {
namespace {

State one_fiber(const Params& P, const Quat& q0) {
  State s;
  s.segments_per_fiber = P.N_seg;
  append_equilibrium_fiber(P, Vec3::Constant(P.box_side / 2), q0, s);
  return s;
}

TEST(Joints, GapsStayBelowBoundOverLongShear) {
  // Fig. 3(a) fiber at its production time step, 1e5 steps (strain 20) of shear. Each step
  // rebuilds the chain along its joints (and the rows carry drift correction), so what is left
  // is round-off accumulated in the rebuild; the bound 1e-6 l = 1.5e-5 b is the issue's.
  ModelSpec spec = test::single_fiber_spec();
  spec.dt = 2e-4;
  const Params P = make_params(spec);
  Simulation sim(P, one_fiber(P, Quat(Eigen::AngleAxisd(1.0, Vec3(1, 1, 0).normalized()))));
  double worst = 0.0;
  for (int k = 0; k < 100000; ++k) {
    sim.step();
    if (k % 100 == 0) worst = std::max(worst, max_joint_gap(P, sim.state()));
  }
  // Seen: 1.8e-13 b (round-off of the rebuild along the joints); 2e-11 b is allowed, far
  // inside the bound of 1e-6 l = 1.5e-5 b.
  EXPECT_LT(worst, 2e-11);
}

class Balance : public ::testing::TestWithParam<JointType> {};

TEST_P(Balance, LoadsSumToZeroOnEverySegment) {
  ModelSpec spec = test::single_fiber_spec();
  spec.joint = GetParam();
  spec.stiffness_hard = 0.1;
  spec.theta_eq = 0.6;
  spec.phi_eq = GetParam() == JointType::pin ? 0.0 : 0.7;
  const Params P = make_params(spec);
  // Bent away from equilibrium so that joint and elastic loads are large.
  ModelSpec bent = spec;
  bent.theta_eq = 0.2;
  bent.phi_eq = -0.4;
  Simulation sim(P, one_fiber(make_params(bent), Quat(Eigen::AngleAxisd(0.7, Vec3(0, 1, 1).normalized()))));
  sim.evaluate();
  const State& s = sim.state();
  const SegmentLoads& L = sim.loads();
  double scale = 0.0;
  for (int i = 0; i < s.segments(); ++i)
    scale = std::max({scale, L.joint[i].norm(), L.elastic[i].norm()});
  for (int i = 0; i < s.segments(); ++i) {
    // Hydrodynamic load from the resistance tensors, independent of the mobility used inside.
    const Vec6 hyd = hydrodynamic_load(P, s.r[i], axis(s.q[i]), sim.velocities()[i]);
    const Vec6 sum = hyd + L.joint[i] + L.elastic[i] + L.contact[i] + L.friction_kinetic[i] +
                     L.friction_static[i];
    // Round-off of the solve: seen <= 3.9e-15 of the largest load; 4e-13 is allowed.
    EXPECT_LE(sum.norm(), 4e-13 * scale) << "segment " << i;
  }
  // Newton's third law: joint forces cancel over the fiber and so do their moments about the
  // origin (with the hinge torques), since each row applies equal and opposite loads.
  Vec3 F = Vec3::Zero(), T = Vec3::Zero();
  for (int i = 0; i < s.segments(); ++i) {
    F += L.joint[i].head<3>();
    T += L.joint[i].tail<3>() + s.r[i].cross(L.joint[i].head<3>());
  }
  // Exact but for the summation's round-off: seen 1.6e-18 and 1.9e-17 of the largest load (and
  // its moment over a fiber length); 2e-16 and 2e-15 are allowed.
  EXPECT_LE(F.norm(), 2e-16 * scale);
  EXPECT_LE(T.norm(), 2e-15 * scale * P.L);
  // And the elastic torques are pairwise opposite: they sum to zero.
  Vec3 Te = Vec3::Zero();
  for (int i = 0; i < s.segments(); ++i) Te += L.elastic[i].tail<3>();
  EXPECT_LE(Te.norm(), 3e-14 * scale);  // seen 2.3e-16 of the largest load
}

INSTANTIATE_TEST_SUITE_P(Joints, Balance, ::testing::Values(JointType::ball, JointType::pin),
                         [](const ::testing::TestParamInfo<JointType>& p) {
                           return std::string(p.param == JointType::pin ? "pin" : "ball");
                         });

TEST(Pin, HingeKeepsE2PerpendicularToNextAxis) {
  // e2_i . p_{i+1} = cos(pi/2) = 0 at every joint while the fiber tumbles and bends in shear.
  // The drift correction holds the violation at the O(dt^2) level: 1e-6 is well above it.
  ModelSpec spec = test::single_fiber_spec();
  spec.joint = JointType::pin;
  spec.theta_eq = 0.6;
  spec.phi_eq = 0.0;
  spec.stiffness = 0.005;  // flexible, so the shear bends it hard
  spec.dt = 2e-4;
  const Params P = make_params(spec);
  Simulation sim(P, one_fiber(P, Quat(Eigen::AngleAxisd(0.9, Vec3(1, 0, 1).normalized()))));
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    sim.step();
    const State& s = sim.state();
    for (int i = 0; i + 1 < P.N_seg; ++i)
      worst = std::max(worst, std::abs((s.q[i] * Vec3::UnitY()).dot(axis(s.q[i + 1]))));
  }
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace flocsim
