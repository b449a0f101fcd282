// Contact forces and friction between fibers (Eqs. 6–7; DESIGN §4.5–4.6).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "dynamics/contacts.h"
#include "dynamics/hydrodynamics.h"
#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"
#include "test_util.h"

namespace flocsim {
namespace {

// Two rigid straight fibers crossing at right angles: a along x at height z0, b along y just
// above it with surface gap h0. Both in a large box.
State crossing_pair(const Params& P, double h0) {
  State s;
  s.segments_per_fiber = P.N_seg;
  const Vec3 c(0.5 * P.box_side, 0.5 * P.box_side, 0.5 * P.box_side);
  append_equilibrium_fiber(P, c, Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX()), s);
  append_equilibrium_fiber(P, c + Vec3(0.0, 0.0, 2.0 + h0),
                           Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitY()), s);
  return s;
}

ModelSpec pair_spec() {
  ModelSpec spec;
  spec.segments = 1;
  spec.aspect_ratio = 30.0;  // l = 30, r_e = 21
  spec.fibers = 2;
  spec.box = 3.0;
  spec.dt = 1e-4;
  return spec;
}

TEST(ContactForce, EqualOppositeAndThePapersLaw) {
  ModelSpec spec = pair_spec();
  spec.shear_rate = 0.0;
  const Params P = make_params(spec);
  for (double h0 : {0.02, 0.1, 0.3}) {
    Simulation sim(P, crossing_pair(P, h0));
    sim.evaluate();
    ASSERT_EQ(sim.contacts().size(), 1u);
    const Contact& c = sim.contacts()[0];
    EXPECT_NEAR(c.h, h0, 1e-12);
    EXPECT_NEAR(c.n.z(), 1.0, 1e-12);  // from a (below) to b (above)
    const Vec6 Fa = sim.loads().contact[c.seg_a], Fb = sim.loads().contact[c.seg_b];
    // F = 900 pi eta0 l b gammadot exp(-20 h), repulsive: a pushed down, b up.
    const double expected = 900.0 * M_PI * P.l * std::exp(-20.0 * h0);
    EXPECT_REL_NEAR(normal_force(P, h0), expected, 1e-14);  // seen 1.4e-16: round-off of exp
    // Integrated linearly implicitly: the force is the law at the gap the step ends with,
    // F(h) - k dt dh/dt, k = -dF/dh = 20 F(h); the solve meets it to round-off (seen 1.1e-13,
    // 1e-11 allowed), and the load on a is that force exactly (seen 0; round-off allowed).
    const auto& V = sim.velocities();
    const Vec3 du = V[c.seg_b].head<3>() + V[c.seg_b].tail<3>().cross(c.G_b) -
                    V[c.seg_a].head<3>() - V[c.seg_a].tail<3>().cross(c.G_a);
    const double implicit = expected - 20.0 * expected * spec.dt * c.n.dot(du);
    EXPECT_REL_NEAR(c.F_N, implicit, 1e-11);
    EXPECT_GT(c.n.dot(du), 0.0);  // pushed apart, so the force is below F(h)
    EXPECT_REL_NEAR(-Fa(2), c.F_N, 1e-14);
    EXPECT_LE((Fa.head<3>() + Fb.head<3>()).norm(), 1e-14 * expected);
  }
  // Beyond the range h_c = 0.33 b there is no contact.
  Simulation far(P, crossing_pair(P, 0.34));
  far.evaluate();
  EXPECT_TRUE(far.contacts().empty());
}

TEST(ContactForce, AttractionChangesSignWhereTheTermsBalance) {
  // 150 exp(-20 h) = A_N exp(-35 h^2) has two roots for A_N = 9 (Sec. 3.5):
  // 35 h^2 - 20 h + ln(150/9) = 0.
  ModelSpec spec;
  spec.attraction = 9.0;
  const Params P = make_params(spec);
  const double disc = std::sqrt(400.0 - 4.0 * 35.0 * std::log(150.0 / 9.0));
  for (double root : {(20.0 - disc) / 70.0, (20.0 + disc) / 70.0}) {
    // The roots in double: F_N / F_rep there is round-off (seen 3e-18); 3e-16 is allowed.
    EXPECT_NEAR(normal_force(P, root) / P.F_rep, 0.0, 3e-16);
    const double eps = 1e-6;
    EXPECT_NE(normal_force(P, root - eps) > 0.0, normal_force(P, root + eps) > 0.0) << root;
  }
  EXPECT_GT(normal_force(P, 0.0), 0.0);   // repulsive at contact
  EXPECT_LT(normal_force(P, 0.29), 0.0);  // attractive between the roots
}

// Relative tangential velocity at the contact point of the first contact, and the friction
// force on a.
struct Slip {
  Vec3 du;
  Vec3 friction;
};
Slip slip(const Simulation& sim) {
  const Contact& c = sim.contacts()[0];
  const auto& V = sim.velocities();
  const Vec3 ua = V[c.seg_a].head<3>() + V[c.seg_a].tail<3>().cross(c.G_a);
  const Vec3 ub = V[c.seg_b].head<3>() + V[c.seg_b].tail<3>().cross(c.G_b) +
                  sim.box().image_velocity(c.nz);
  const Vec3 du = ub - ua;
  return {du - du.dot(c.n) * c.n, c.friction};
}

// Two crossing fibers that the shear presses together: a along the vorticity axis y, b across
// it along the extensional axis p_b = (1, 0, 1)/sqrt(2), touching with normal n along the
// compressional axis (-1, 0, 1)/sqrt(2). b is shifted by 10 b along its axis so that, without
// friction, its contact point slides along p_b at E (10 p_b) = 5 b gammadot relative to a.
State pressed_pair(const Params& P, double h0) {
  State s;
  s.segments_per_fiber = P.N_seg;
  const Vec3 c(0.5 * P.box_side, 0.5 * P.box_side, 0.5 * P.box_side);
  const Vec3 n = Vec3(-1.0, 0.0, 1.0).normalized(), p_b = Vec3(1.0, 0.0, 1.0).normalized();
  append_equilibrium_fiber(P, c, Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitY()), s);
  append_equilibrium_fiber(P, c + (2.0 + h0) * n + 10.0 * p_b,
                           Quat::FromTwoVectors(Vec3::UnitZ(), p_b), s);
  return s;
}

TEST(Friction, HugeStaticFrictionLocksCrossingFibers) {
  ModelSpec spec = pair_spec();
  spec.mu_stat = 1e9;
  const Params P = make_params(spec);
  Simulation sim(P, pressed_pair(P, 0.25));
  int steps_in_contact = 0;
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    sim.evaluate();
    if (sim.contacts().empty()) break;
    ++steps_in_contact;
    ASSERT_TRUE(sim.contacts()[0].stuck);
    // Relative to the flow's velocity scale l gammadot = 30 b gammadot, the stuck rows hold the
    // slip to the round-off of the solve.
    worst = std::max(worst, slip(sim).du.norm());
    sim.step();
  }
  EXPECT_GT(steps_in_contact, 500);
  EXPECT_LT(worst, 1e-9 * P.l);
}

TEST(Friction, WithoutFrictionFibersSlideFreely) {
  ModelSpec spec = pair_spec();
  spec.mu_stat = 0.0;
  const Params P = make_params(spec);
  Simulation sim(P, pressed_pair(P, 0.25));
  sim.evaluate();
  ASSERT_EQ(sim.contacts().size(), 1u);
  EXPECT_FALSE(sim.contacts()[0].stuck);
  EXPECT_EQ(sim.contacts()[0].friction.norm(), 0.0);
  // The free slip of the construction above, 5 b gammadot along p_b; 5% covers the turn that
  // the normal force, acting 10 b from b's centre, gives b (2% here).
  EXPECT_NEAR(slip(sim).du.norm(), 5.0, 0.25);
}

TEST(Friction, KineticFrictionOpposesTheSlip) {
  // mu_kin |F_N| ~ 30 is below the ~100 that would stop the slip: a true sliding contact.
  ModelSpec spec = pair_spec();
  spec.mu_stat = 0.0;
  spec.mu_kin = 0.05;
  const Params P = make_params(spec);
  Simulation sim(P, pressed_pair(P, 0.25));
  int sliding_steps = 0;
  for (int k = 0; k < 2000; ++k) {
    sim.evaluate();
    if (sim.contacts().empty()) break;
    const Slip s = slip(sim);
    const Contact& c = sim.contacts()[0];
    ASSERT_GT(s.du.norm(), 1e-6);
    // On a the force points along the velocity of b relative to a: it drags a along with b,
    // i.e. opposes a's motion relative to b, with magnitude mu_kin |F_N|.
    EXPECT_GT(s.friction.dot(s.du), 0.0);
    // The direction is refined from the slip of the latest solve until it no longer changes:
    // seen aligned to 3.3e-16 and the magnitude exact to 3e-16; 3e-14 is allowed for both.
    EXPECT_NEAR(s.friction.normalized().dot(s.du.normalized()), 1.0, 3e-14);
    EXPECT_REL_NEAR(s.friction.norm(), spec.mu_kin * std::abs(c.F_N), 3e-14);
    ++sliding_steps;
    sim.step();
  }
  EXPECT_GT(sliding_steps, 100);
}

TEST(Friction, KineticFrictionNeverReversesTheSlip) {
  // mu_kin >> mu_stat: the kinetic force is capped at the force that stops the slip.
  ModelSpec spec = pair_spec();
  spec.mu_stat = 0.01;
  spec.mu_kin = 100.0;
  const Params P = make_params(spec);
  Simulation sim(P, pressed_pair(P, 0.25));
  sim.evaluate();
  ASSERT_EQ(sim.contacts().size(), 1u);
  const Slip s = slip(sim);
  EXPECT_FALSE(sim.contacts()[0].stuck);
  EXPECT_LT(s.friction.norm(), spec.mu_kin * std::abs(sim.contacts()[0].F_N));
  // The slip is stopped, not reversed: at the cap the contact rolls, its slip only the stuck
  // rows' compliance (seen 1e-9 of the 5 b gammadot it would have freely; 1e-7 is allowed).
  ModelSpec frictionless = pair_spec();
  frictionless.mu_stat = 0.0;
  Simulation slide(make_params(frictionless), pressed_pair(P, 0.25));
  slide.evaluate();
  const Vec3 free_slip = slip(slide).du;
  EXPECT_LT(s.du.norm(), 1e-7 * free_slip.norm());
}

TEST(Friction, CoulombThresholdSticksJustBelowTheLimitAndSlidesJustAbove) {
  // Eq. 7 at its threshold. Held stuck, the pressed pair needs a friction force |F_s| = r |F_N|.
  // A stuck contact's solve does not depend on mu_stat, so with mu_stat = r (1 + 1e-6) the same
  // solve (the same bits) must keep it stuck, and with mu_stat = r (1 - 1e-6) release it: the
  // threshold is mu_stat |F_N| itself, not a fraction or a multiple of it.
  ModelSpec spec = pair_spec();
  spec.mu_stat = 1e9;
  Simulation held(make_params(spec), pressed_pair(make_params(spec), 0.25));
  held.evaluate();
  ASSERT_EQ(held.contacts().size(), 1u);
  ASSERT_TRUE(held.contacts()[0].stuck);
  const double r = held.contacts()[0].friction.norm() / std::abs(held.contacts()[0].F_N);
  ASSERT_GT(r, 1e-3);  // the shear does load the contact tangentially
  for (const double margin : {1e-6, -1e-6}) {
    ModelSpec at = pair_spec();
    at.mu_stat = r * (1.0 + margin);
    const Params P = make_params(at);
    Simulation sim(P, pressed_pair(P, 0.25));
    sim.evaluate();
    ASSERT_EQ(sim.contacts().size(), 1u);
    const Contact& c = sim.contacts()[0];
    EXPECT_EQ(c.stuck, margin > 0.0) << "mu_stat = r (1 + " << margin << "), r = " << r;
    if (c.stuck) {
      EXPECT_LE(c.friction.norm(), at.mu_stat * std::abs(c.F_N));
      EXPECT_LT(slip(sim).du.norm(), 1e-9 * P.l);  // held: the slip of the stuck rows' round-off
    } else {
      EXPECT_EQ(c.friction.norm(), 0.0);  // mu_kin = 0: released, it carries no friction
      EXPECT_GT(slip(sim).du.norm(), 1e-3);
    }
  }
}

// The pressed pair of `pressed_pair` at strain `strain` with a's centre at height z_a, so that
// b (centre 8.7 b above a's) lies across the top z face when z_a is near the box side: b is then
// stored as the image that the Lees–Edwards lattice puts inside the box, shifted by
// -(delta, 0, side) (DESIGN §4.8).
State pressed_pair_at(const Params& P, double h0, double strain, double z_a) {
  State s = pressed_pair(P, h0);
  const Vec3 move(0.0, 0.0, z_a - s.r[0].z());
  for (Vec3& r : s.r) r += move;
  s.strain = strain;
  const LeesEdwardsBox box = LeesEdwardsBox::at_strain(P.box_side, strain);
  if (s.r[1].z() >= P.box_side) s.r[1] -= Vec3(box.offset, 0.0, P.box_side);
  return s;
}

// A pair through the sheared z face and the same pair inside the box are the same physics seen
// from frames that move relative to each other with the flow: every contact quantity is equal,
// and every segment's velocity relative to the ambient flow at its own stored centre is equal.
void expect_same_pair_through_the_face(const ModelSpec& spec, bool stuck) {
  const Params P = make_params(spec);
  const double strain = 0.37;  // delta = 0.37 side: the image lattice is sheared
  Simulation inside(P, pressed_pair_at(P, 0.25, strain, 0.5 * P.box_side));
  Simulation across(P, pressed_pair_at(P, 0.25, strain, P.box_side - 3.0));
  inside.evaluate();
  across.evaluate();
  ASSERT_EQ(inside.contacts().size(), 1u);
  ASSERT_EQ(across.contacts().size(), 1u);
  const Contact &a = inside.contacts()[0], &b = across.contacts()[0];
  ASSERT_EQ(a.nz, 0);
  ASSERT_NE(b.nz, 0);  // found through the z image
  EXPECT_EQ(a.stuck, stuck);
  EXPECT_EQ(b.stuck, stuck);
  // Positions differ by lattice vectors of 180 b and the flow by 180 b gammadot across the face,
  // so the two solves see the same numbers up to round-off of that size (velocities ~1e-16 x
  // 180 b gammadot x the solve's amplification). Seen: <= 5.3e-13 (velocities relative to the
  // flow), 2.4e-13 (friction, relative), 1.7e-13 (F_N); 5e-11 is allowed. A wrong image
  // velocity changes the sliding friction's direction by O(1).
  const double tol = 5e-11;
  EXPECT_NEAR(b.h, a.h, tol);
  EXPECT_LE((b.n - a.n).norm(), tol);
  EXPECT_REL_NEAR(b.F_N, a.F_N, tol);
  EXPECT_LE((b.friction - a.friction).norm(), tol * a.friction.norm()) << "friction inside "
      << a.friction.transpose() << ", through the face " << b.friction.transpose();
  const Vec3 slip_a = slip(inside).du, slip_b = slip(across).du;
  EXPECT_LE((slip_b - slip_a).norm(), tol * std::max(1.0, slip_a.norm()))
      << "slip inside " << slip_a.transpose() << ", through the face " << slip_b.transpose();
  for (int i = 0; i < 2; ++i) {
    const Vec3 u_in = inside.velocities()[i].head<3>() - shear_velocity(inside.state().r[i]);
    const Vec3 u_across = across.velocities()[i].head<3>() - shear_velocity(across.state().r[i]);
    EXPECT_LE((u_across - u_in).norm(), tol * std::max(1.0, u_in.norm())) << "segment " << i;
    EXPECT_LE((across.velocities()[i].tail<3>() - inside.velocities()[i].tail<3>()).norm(),
              tol * std::max(1.0, inside.velocities()[i].tail<3>().norm()))
        << "segment " << i;
  }
}

TEST(ContactAcrossTheShearedFace, StuckContactEqualsThePairInsideTheBox) {
  ModelSpec spec = pair_spec();
  spec.mu_stat = 1e9;
  expect_same_pair_through_the_face(spec, true);
}

TEST(ContactAcrossTheShearedFace, SlidingContactEqualsThePairInsideTheBox) {
  // Sliding with kinetic friction: the friction force follows the slip velocity, which across
  // the face includes the image's velocity, -nz side gammadot in x (a wrong sign there would
  // turn the force along a slip of ~360 b gammadot).
  ModelSpec spec = pair_spec();
  spec.mu_stat = 0.0;
  spec.mu_kin = 0.05;
  expect_same_pair_through_the_face(spec, false);
}

TEST(Friction, DenseSuspensionRespectsTheCoulombBoundEveryStep) {
  // Paper's Fig. 3(a) fibers at nL^3 = 20 in a 1.5 L box, mu_stat = 1 so that many contacts
  // reach the static limit and slide. |F_fric| <= mu_stat |F_N| is exact for stuck contacts:
  // a relative 1e-12 allows round-off only.
  ModelSpec spec;
  spec.mu_stat = 1.0;
  const Params P = make_params(spec);
  Simulation sim(P, random_suspension(P, 3));
  int stuck_checked = 0, sliding_seen = 0;
  for (int k = 0; k < 5000; ++k) {
    sim.step();
    for (const Contact& c : sim.contacts()) {
      if (c.stuck) {
        ++stuck_checked;
        ASSERT_LE(c.friction.norm(), 1.0 * std::abs(c.F_N) * (1.0 + 1e-12)) << "step " << k;
      } else {
        ++sliding_seen;
      }
    }
  }
  EXPECT_GT(stuck_checked, 1000);
  EXPECT_GT(sliding_seen, 10);
  EXPECT_GT(sim.diagnostics().contacts, 0);
}

TEST(Suspension, DenseRunStaysPhysical) {
  // nL^3 = 20, N_seg = 5, r_p = 75, zeta = 1.5, mu_stat = 20: no NaN, no fiber passing through
  // another (the repulsion keeps every gap far above -2b, where axes would cross), joints closed.
  // At the Fig. 3 scenes' step, gammadot dt = 1e-3, to strain 4 (4000 steps, formerly 1e5 at
  // 2e-4 to strain 20): from one contact at strain 0 the suspension gathers 28 contacts and a
  // stuck cluster of 11 fibers by strain 1 and one of ~46 of the 68 fibers by strain 3, with a
  // few contacts sliding: the contact, friction and large-cluster paths of the long run.
  ModelSpec spec;
  spec.mu_stat = 20.0;
  spec.dt = 1e-3;
  const Params P = make_params(spec);
  Simulation sim(P, random_suspension(P, 11), 2);
  double min_gap = std::numeric_limits<double>::infinity(), worst_joint = 0.0;
  int stuck_seen = 0, sliding_seen = 0, largest_cluster = 0, solver_failures = 0;
  const int steps = static_cast<int>(std::lround(4.0 / spec.dt));
  for (int k = 0; k < steps; ++k) {
    sim.step();
    for (const Contact& c : sim.contacts()) min_gap = std::min(min_gap, c.h);
    stuck_seen += sim.diagnostics().stuck;
    sliding_seen += sim.diagnostics().sliding;
    solver_failures += sim.diagnostics().solver_failures;  // of this step
    largest_cluster = std::max(largest_cluster, sim.diagnostics().largest_cluster);
    if (k % 50 == 0) {
      worst_joint = std::max(worst_joint, max_joint_gap(P, sim.state()));
      for (const Vec3& r : sim.state().r) ASSERT_TRUE(r.allFinite()) << "step " << k;
    }
  }
  EXPECT_EQ(solver_failures, 0);
  EXPECT_GT(min_gap, -0.5);
  EXPECT_LT(worst_joint, 1e-6 * P.l);
  EXPECT_GT(stuck_seen, 10000);  // the friction paths were exercised (seen: 1.7e5 stuck)...
  EXPECT_GT(sliding_seen, 100);
  EXPECT_GE(largest_cluster, 20);  // ...in a large cluster (seen: 49 fibers)
}

}  // namespace
}  // namespace flocsim
