#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "dynamics/box.h"
#include "dynamics/hydrodynamics.h"
#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"
#include "test_util.h"

namespace flocsim {
namespace {

TEST(LeesEdwards, MinimumImageMatchesBruteForceOverShiftedImages) {
  // Brute force: every image k_z (delta, 0, side) + (k_x side, k_y side, 0) with k in -1..1
  // (k_x -2..2 covers the shift). Where the nearest image is closer than side/2 it is unique and
  // the minimum-image rule must find it exactly (to round-off: seen 1.8e-16 side; 2e-14 side
  // is allowed).
  SplitMix64 rng(7);
  const double side = 10.0;
  int checked = 0;
  for (double frac : {0.0, 0.3, 0.999, 0.5}) {
    const LeesEdwardsBox box{side, frac * side};
    for (int trial = 0; trial < 20000; ++trial) {
      const Vec3 a(rng.uniform() * side, rng.uniform() * side, rng.uniform() * side);
      const Vec3 b(rng.uniform() * side, rng.uniform() * side, rng.uniform() * side);
      double best = std::numeric_limits<double>::infinity();
      for (int kz = -1; kz <= 1; ++kz)
        for (int ky = -1; ky <= 1; ++ky)
          for (int kx = -2; kx <= 2; ++kx) {
            const Vec3 image = b + Vec3(kz * box.offset + kx * side, ky * side, kz * side);
            best = std::min(best, (image - a).norm());
          }
      if (best >= side / 2) continue;
      ++checked;
      EXPECT_NEAR(box.minimum_image(b - a).norm(), best, 2e-14 * side);
    }
  }
  EXPECT_GT(checked, 10000);
}

TEST(LeesEdwards, InlineRoundingIsStdRoundBitForBit) {
  // The minimum image rounds with round_half_away instead of std::round; the trajectories stay
  // bit for bit only if the two agree on every double, sign of zero included. Halves, their
  // neighbours one ulp away, signed zeros, the 2^52 edge, huge, infinite and NaN values, and
  // random ones over many scales.
  std::vector<double> values = {0.0,  -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0.49999999999999994,
                                -0.49999999999999994, 0x1p52, -0x1p52, 0x1p52 - 0.5, 0x1p53 + 2.0,
                                1e300, -1e300, std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::denorm_min()};
  for (double h = 0.5; h < 1e5; h += 1.0)
    for (double x : {h, -h}) {
      values.push_back(x);
      values.push_back(std::nextafter(x, 0.0));
      values.push_back(std::nextafter(x, 2.0 * x));
    }
  SplitMix64 rng(11);
  for (int k = 0; k < 200000; ++k)
    values.push_back((rng.uniform() - 0.5) * std::pow(10.0, 8.0 * rng.uniform() - 3.0));
  for (double x : values) {
    const double expected = std::round(x), got = round_half_away(x);
    ASSERT_EQ(expected, got) << "x = " << x;
    ASSERT_EQ(std::signbit(expected), std::signbit(got)) << "x = " << x;
  }
  EXPECT_TRUE(std::isnan(round_half_away(std::numeric_limits<double>::quiet_NaN())));
}

TEST(LeesEdwards, MinimumImageWithoutDivisionsIsTheFormulaBitForBit) {
  // minimum_image skips the division where a component is well inside a box; the result must be
  // DESIGN §4.8's formula with std::round, to the bit and sign of zero, and nz the same.
  SplitMix64 rng(13);
  const double side = 300.0;
  for (double frac : {0.0, 0.37, 0.999}) {
    const LeesEdwardsBox box{side, frac * side};
    std::vector<Vec3> separations;
    for (double c : {0.0, -0.0, 0.25 * side, -0.25 * side, std::nextafter(0.25 * side, 0.0),
                     0.5 * side, -0.5 * side, side, 1.5 * side})
      separations.emplace_back(c, -c, c);
    for (int trial = 0; trial < 100000; ++trial) {
      const double scale = trial % 2 == 0 ? 0.6 * side : 3.0 * side;
      separations.emplace_back((rng.uniform() - 0.5) * scale, (rng.uniform() - 0.5) * scale,
                               (rng.uniform() - 0.5) * scale);
    }
    for (const Vec3& s0 : separations) {
      Vec3 expected = s0;
      const double kz = std::round(expected.z() / side);
      expected.x() -= kz * box.offset;
      expected.z() -= kz * side;
      expected.x() -= side * std::round(expected.x() / side);
      expected.y() -= side * std::round(expected.y() / side);
      int nz = -99;
      const Vec3 got = box.minimum_image(s0, &nz);
      ASSERT_EQ(std::memcmp(expected.data(), got.data(), sizeof(Vec3)), 0) << s0.transpose();
      ASSERT_EQ(nz, static_cast<int>(kz));
    }
  }
}

TEST(LeesEdwards, WrapShiftIsALatticeVectorIntoTheBox) {
  const LeesEdwardsBox box{10.0, 3.7};
  for (const Vec3& c : {Vec3(5, 5, 12), Vec3(-1, 11, -3), Vec3(25, -4, 5), Vec3(0, 0, 0)}) {
    const Vec3 moved = c + box.wrap_shift(c);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(moved[k], 0.0);
      EXPECT_LT(moved[k], 10.0);
    }
    EXPECT_NEAR(box.minimum_image(moved - c).norm(), 0.0, 1e-12);  // the same point, an image
  }
}

TEST(LeesEdwards, FiberCrossingTheTopFaceKeepsShapeAndFollowsTheLocalFlow) {
  // A fiber has no mean motion across the gradient direction, so we carry it through the top
  // face by hand (a small z displacement every step) and let the box wrap it.
  ModelSpec spec = test::single_fiber_spec();
  spec.box = 1.5;
  spec.dt = 2e-4;
  const Params P = make_params(spec);
  State s;
  s.segments_per_fiber = P.N_seg;
  append_equilibrium_fiber(P, Vec3(0.5 * P.box_side, 0.5 * P.box_side, P.box_side - 0.5),
                           Quat(Eigen::AngleAxisd(0.3, Vec3::UnitX())), s);
  Simulation sim(P, s);
  const Quat q_eq = equilibrium_rotation(P.spec.theta_eq, P.spec.phi_eq);

  // Velocity of the centre of mass relative to the ambient flow at the centre of mass.
  auto relative_velocity = [&] {
    sim.evaluate();
    Vec3 v = Vec3::Zero();
    for (int i = 0; i < P.N_seg; ++i) v += sim.velocities()[i].head<3>();
    return Vec3(v / P.N_seg - shear_velocity(fiber_center(sim.state(), 0)));
  };
  auto shape = [&] {
    Eigen::VectorXd psi(3 * (P.N_seg - 1));
    for (int i = 0; i + 1 < P.N_seg; ++i)
      psi.segment<3>(3 * i) = joint_deviation(sim.state().q[i], sim.state().q[i + 1], q_eq);
    return psi;
  };

  bool wrapped = false;
  double previous_change = 0.0;  // shape change of an ordinary step [rad]
  for (int k = 0; k < 4000 && !wrapped; ++k) {
    const Vec3 u_before = relative_velocity();
    const Eigen::VectorXd shape_before = shape();
    const double z_before = fiber_center(sim.state(), 0).z();
    for (auto& r : sim.mutable_state().r) r.z() += 5e-4;
    sim.step();
    if (fiber_center(sim.state(), 0).z() < z_before - 0.5 * P.box_side) {
      wrapped = true;
      // The shape changes by one ordinary step of shear bending, nothing more (the flow at the
      // new place differs by a uniform x velocity, which does not bend)...
      EXPECT_LT((shape() - shape_before).norm(), 1.5 * previous_change + 1e-12);
      EXPECT_LT(max_joint_gap(P, sim.state()), 3e-12);  // seen 2.8e-14 b: round-off
      // ...and the fiber follows the local flow at its new place: its velocity relative to the
      // flow changes by one step's worth, not by the box side a wrong image velocity would add.
      EXPECT_LT((relative_velocity() - u_before).norm(), 1e-3);
    }
    previous_change = (shape() - shape_before).norm();
  }
  EXPECT_TRUE(wrapped);
}

}  // namespace
}  // namespace flocsim
