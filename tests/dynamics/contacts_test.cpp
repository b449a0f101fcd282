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
  ModelSpec held = spec;
  held.mu_stat = std::numeric_limits<double>::infinity();
  const Params P_held = make_params(held);
  Simulation sim(P, pressed_pair(P, 0.25));
  int sliding_steps = 0;
  for (int k = 0; k < 2000; ++k) {
    sim.evaluate();
    if (sim.contacts().empty()) break;
    const Slip s = slip(sim);
    ASSERT_GT(s.du.norm(), 1e-6);
    // On a the force points along the velocity of b relative to a: it drags a along with b,
    // i.e. opposes a's motion relative to b, with magnitude mu_kin |F_N|.
    EXPECT_GT(s.friction.dot(s.du), 0.0);
    // The direction is refined from the slip of the latest solve until it no longer changes:
    // seen aligned to 3.3e-16; 3e-14 is allowed. F_N is that of the solve that released the
    // contact (friction.h), the first, all-stuck solve here, which a stuck run of the same state
    // repeats (seen equal to 1e-16; 3e-14 allowed). It formerly was the last solve's F_N, which
    // differs by 9e-5 here through the friction's own torque.
    EXPECT_NEAR(s.friction.normalized().dot(s.du.normalized()), 1.0, 3e-14);
    Simulation stuck(P_held, sim.state());
    stuck.evaluate();
    ASSERT_EQ(stuck.contacts().size(), 1u);
    EXPECT_REL_NEAR(s.friction.norm(), spec.mu_kin * std::abs(stuck.contacts()[0].F_N), 3e-14);
    ++sliding_steps;
    sim.step();
  }
  EXPECT_GT(sliding_steps, 100);
}

// The crossing pair of `crossing_pair` in shear, worked out by hand from the segments'
// mobilities (hydrodynamics.h). a lies along the flow x, b along the vorticity y, b's centre
// 2 + h0 above a's: n = z and the contact point sits on the line of centres, G_a = g n,
// G_b = -g n with g = 1 + h0/2. A force F at the contact point moves it by W_s F, where
// W_s = A^-1 - [G]x C^-1 [G]x (translation plus the turn its torque G x F gives); a force F on
// a and -F on b changes du = u_b - u_a by -W F with W = W_a + W_b. With both axes in the
// contact plane, n is an eigenvector of W: the normal force and the friction do not mix.
struct CrossingPairByHand {
  Vec3 n;
  Vec3 G_a, G_b;
  Vec3 du_free;     // u_b - u_a of the free segments at the contact point [b gammadot]
  Mat3 W;           // contact mobility W_a + W_b [1/(eta0 b)]
  double F_N = 0;   // end-of-step normal force, F(h0) / (1 + W_nn k dt) (contacts.h)
  Vec3 F_hold;      // static force on a that stops the slip: W_t F = du_free in the plane
};

CrossingPairByHand crossing_pair_by_hand(const Params& P, const State& s, double h0) {
  CrossingPairByHand x;
  x.n = Vec3::UnitZ();
  const double g = 1.0 + 0.5 * h0;
  x.G_a = g * x.n;
  x.G_b = -g * x.n;
  auto cross_matrix = [](const Vec3& v) {
    Mat3 m;
    m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
    return m;
  };
  auto point_mobility = [&](int seg, const Vec3& G) {
    const SegmentMobility M = segment_mobility(P, axis(s.q[seg]));
    return Mat3(M.A_inv - cross_matrix(G) * M.C_inv * cross_matrix(G));
  };
  auto point_velocity = [&](int seg, const Vec3& G) {
    const Vec6 V = free_segment_velocity(P, s.r[seg], axis(s.q[seg]));
    return Vec3(V.head<3>() + V.tail<3>().cross(G));
  };
  x.du_free = point_velocity(1, x.G_b) - point_velocity(0, x.G_a);
  x.W = point_mobility(0, x.G_a) + point_mobility(1, x.G_b);
  const double F_h = normal_force(P, h0), k = normal_stiffness(P, h0);
  x.F_N = F_h / (1.0 + x.n.dot(x.W * x.n) * k * P.spec.dt);
  // The tangential block of W, inverted in the plane (x, y) of the contact.
  const Eigen::Matrix2d W_t = x.W.topLeftCorner<2, 2>();
  const Eigen::Vector2d F_t = W_t.inverse() * x.du_free.head<2>();
  x.F_hold = Vec3(F_t.x(), F_t.y(), 0.0);
  return x;
}

TEST(Friction, SlidingContactMovesAsTheMobilitiesGiveWhenTheKineticForceIsBelowTheHoldingForce) {
  // Eq. 7 at 0 < mu_kin |F_N| < S (S = |F_hold|, the force that would keep the contact stuck),
  // mu_stat = 0 so that the contact slides: the friction is mu_kin |F_N| along the slip and the
  // slip is du = du_free - W F_kin, the only self-consistent sliding motion.
  ModelSpec spec = pair_spec();
  spec.mu_stat = 0.0;
  const double h0 = 0.25;
  Params P = make_params(spec);
  const State s = crossing_pair(P, h0);
  const CrossingPairByHand x = crossing_pair_by_hand(P, s, h0);
  ASSERT_LT(std::abs(x.du_free.z()), 1e-12);  // the free motion slides, it does not approach
  ASSERT_GT(x.du_free.norm(), 1.0);           // ~1.7 b gammadot along x
  const double S = x.F_hold.norm();
  spec.mu_kin = 0.5 * S / x.F_N;  // half the holding force
  P = make_params(spec);
  Simulation sim(P, s);
  sim.evaluate();
  ASSERT_EQ(sim.contacts().size(), 1u);
  const Contact& c = sim.contacts()[0];
  // The geometry and the normal force as worked out (round-off of the closest-point routine
  // and of the one-row solve: seen exact; 1e-12 allowed).
  EXPECT_LE((c.G_a - x.G_a).norm(), 1e-12);
  EXPECT_LE((c.G_b - x.G_b).norm(), 1e-12);
  EXPECT_REL_NEAR(c.F_N, x.F_N, 1e-12);
  EXPECT_FALSE(c.stuck);
  const double f = spec.mu_kin * std::abs(x.F_N);
  const Vec3 F_kin = f * x.du_free.normalized();  // du stays along du_free: W is diagonal here
  const Vec3 du = x.du_free - x.W * F_kin;
  // du = du_free / 2 here, a genuine slide. The solve differs from the hand computation by
  // round-off (seen 2.3e-16 relative for the slip, 2.2e-16 for the force); 1e-12 is allowed. Any cap, or a force along anything but the slip,
  // is off by O(1).
  EXPECT_LE((slip(sim).du - du).norm(), 1e-12 * du.norm())
      << "slip " << slip(sim).du.transpose() << ", by hand " << du.transpose();
  EXPECT_LE((c.friction - F_kin).norm(), 1e-12 * f)
      << "friction " << c.friction.transpose() << ", by hand " << F_kin.transpose();
  EXPECT_EQ(sim.diagnostics().kinetic_over_holding, 0);
  // One re-solve, after the release; its slip is along the impending slip (W diagonal), so no
  // pass re-aims the force, and the normal row holds (the pair is pressed).
  EXPECT_EQ(sim.diagnostics().coulomb_release_passes, 1);
  EXPECT_EQ(sim.diagnostics().coulomb_direction_passes, 0);
  EXPECT_EQ(sim.diagnostics().coulomb_normal_passes, 0);
  EXPECT_EQ(sim.diagnostics().coulomb_iterations, 1);
}

TEST(Friction, KineticForceAboveTheHoldingForceIsNotCappedAndActsAlongTheImpendingSlip) {
  // mu_kin |F_N| = 3 S > S: no sliding motion is self-consistent (friction.h). The force is the
  // full mu_kin |F_N| of Eq. 7, along the impending slip (the static force at release, F_hold),
  // and the slip it gives, du = du_free - W F_kin = -2 du_free, reverses within the step; the
  // direction is not re-aimed along that reversed slip. (The cap at the holding force, which
  // makes such a contact hold, is no longer the default, since it departs from Eq. 7 and makes
  // mu_kin >> mu_stat act as mu_stat = mu_kin; it is contact.kinetic_law = "no_reversal", tested
  // below.)
  ModelSpec spec = pair_spec();
  spec.mu_stat = 0.01;
  const double h0 = 0.25;
  Params P = make_params(spec);
  const State s = crossing_pair(P, h0);
  const CrossingPairByHand x = crossing_pair_by_hand(P, s, h0);
  const double S = x.F_hold.norm();
  ASSERT_GT(S, spec.mu_stat * x.F_N);  // mu_stat does not hold the contact
  spec.mu_kin = 3.0 * S / x.F_N;
  P = make_params(spec);
  Simulation sim(P, s);
  sim.evaluate();
  ASSERT_EQ(sim.contacts().size(), 1u);
  const Contact& c = sim.contacts()[0];
  EXPECT_FALSE(c.stuck);
  const double f = spec.mu_kin * std::abs(c.F_N);
  const Vec3 F_kin = f * x.F_hold.normalized();
  // Round-off as in the test above (seen 2.2e-16 for the force, 2.3e-16 for the slip); 1e-12
  // allowed.
  EXPECT_REL_NEAR(c.friction.norm(), f, 1e-12);
  EXPECT_LE((c.friction - F_kin).norm(), 1e-12 * f)
      << "friction " << c.friction.transpose() << ", by hand " << F_kin.transpose();
  const Vec3 du = x.du_free - x.W * F_kin;
  EXPECT_LE((slip(sim).du - du).norm(), 1e-12 * du.norm())
      << "slip " << slip(sim).du.transpose() << ", by hand " << du.transpose();
  EXPECT_LT(slip(sim).du.dot(x.du_free), 0.0);  // reversed
  EXPECT_EQ(sim.diagnostics().kinetic_over_holding, 1);
}

TEST(Friction, NoReversalKeepsAContactThatItsKineticForceWouldHoldStuck) {
  // The same pair and mu_kin |F_N| = 3 S with contact.kinetic_law = "no_reversal": the contact
  // is released only above max(mu_stat, mu_kin) |F_N|, so it stays stuck, holding by its own
  // rows' static force F_hold, and its contact point does not slip (du = du_free - W F_hold = 0
  // by the definition of F_hold). No released contact carries a kinetic force above the force
  // that held it. With mu_kin < S / |F_N| the two laws are the same.
  ModelSpec spec = pair_spec();
  spec.mu_stat = 0.01;
  spec.kinetic_law = KineticLaw::no_reversal;
  const double h0 = 0.25;
  Params P = make_params(spec);
  const State s = crossing_pair(P, h0);
  const CrossingPairByHand x = crossing_pair_by_hand(P, s, h0);
  const double S = x.F_hold.norm();
  spec.mu_kin = 3.0 * S / x.F_N;
  P = make_params(spec);
  Simulation sim(P, s);
  sim.evaluate();
  ASSERT_EQ(sim.contacts().size(), 1u);
  const Contact& c = sim.contacts()[0];
  EXPECT_TRUE(c.stuck);
  // The stuck rows let the contact slip at their relative compliance (kStuckContactCompliance =
  // 1e-9), so the force is 1e-9 short of F_hold and the contact creeps at 1e-9 du_free; 1e-8
  // allowed. Released, it would carry 3 S and slip at -2 du_free (the test above).
  EXPECT_LE((c.friction - x.F_hold).norm(), 1e-8 * S)
      << "friction " << c.friction.transpose() << ", holding force " << x.F_hold.transpose();
  EXPECT_LE(slip(sim).du.norm(), 1e-8 * x.du_free.norm()) << slip(sim).du.transpose();
  EXPECT_EQ(sim.diagnostics().kinetic_over_holding, 0);
  // Below the holding force the law does not matter: bit for bit the default law.
  spec.mu_kin = 0.5 * S / x.F_N;
  Simulation capped(make_params(spec), s);
  capped.evaluate();
  spec.kinetic_law = KineticLaw::eq7;
  Simulation literal(make_params(spec), s);
  literal.evaluate();
  EXPECT_EQ(capped.contacts()[0].friction, literal.contacts()[0].friction);
  EXPECT_EQ(capped.velocities(), literal.velocities());
}

TEST(Friction, KineticForceAboveTheHoldingForceActsAlongTheImpendingSlipEveryStep) {
  // The pair that the shear presses together (`pressed_pair`), mu_kin = 100 >> mu_stat = 0.01:
  // every step the contact is released again and carries exactly mu_kin |F_N| (F_N of the
  // releasing solve) along the force that would hold it stuck in that step's state, which a
  // stuck solve of the same state gives (mu_stat = inf), and slides backwards. The friction's
  // torques push the pair apart (seen: the gap grows from 0.25 b past h_c in 31 steps); the
  // slip shrinks with the normal force instead of growing.
  ModelSpec spec = pair_spec();
  spec.mu_stat = 0.01;
  spec.mu_kin = 100.0;
  spec.dt = 1e-3;
  const Params P = make_params(spec);
  ModelSpec held = spec;
  held.mu_stat = std::numeric_limits<double>::infinity();
  const Params P_held = make_params(held);
  Simulation sim(P, pressed_pair(P, 0.25));
  double first_slip = 0.0, worst_slip = 0.0;
  int steps_in_contact = 0, over_holding = 0;
  for (int k = 0; k < 2000; ++k) {
    sim.evaluate();
    if (sim.contacts().size() != 1u) break;
    ++steps_in_contact;
    const Contact& c = sim.contacts()[0];
    ASSERT_FALSE(c.stuck) << "step " << k;
    Simulation stuck(P_held, sim.state());
    stuck.evaluate();
    ASSERT_EQ(stuck.contacts().size(), 1u);
    ASSERT_TRUE(stuck.contacts()[0].stuck);
    const Vec3 F_hold = stuck.contacts()[0].friction;
    // The releasing solve of `sim` is the stuck solve of `stuck`, the same arithmetic: seen
    // <= 2e-16 relative; 1e-12 allowed. A capped force is off by ~100x, one re-aimed along the
    // reversed slip points the other way, one re-read from the last solve's F_N is off by 3 %.
    EXPECT_REL_NEAR(c.friction.norm(), spec.mu_kin * std::abs(stuck.contacts()[0].F_N), 1e-12)
        << "step " << k;
    EXPECT_NEAR(c.friction.normalized().dot(F_hold.normalized()), 1.0, 1e-12) << "step " << k;
    EXPECT_GT(c.friction.norm(), F_hold.norm()) << "step " << k;
    const Slip sl = slip(sim);
    EXPECT_LT(sl.du.dot(F_hold), 0.0) << "step " << k;  // the slip reverses
    over_holding += sim.diagnostics().kinetic_over_holding;
    if (k == 0) first_slip = sl.du.norm();
    worst_slip = std::max(worst_slip, sl.du.norm());
    sim.step();
  }
  EXPECT_GE(steps_in_contact, 10);
  EXPECT_EQ(over_holding, steps_in_contact);
  // Bounded: no step slides faster than the first (seen: the first is the fastest, 784 b gammadot).
  EXPECT_LE(worst_slip, first_slip);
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

TEST(Friction, InfiniteStaticFrictionNeverReleasesAContact) {
  // contact.mu_stat = inf, the paper's mu -> infinity (Fig. 13 B): in a dense suspension of the
  // Fig. 3(a) fibers to strain 1.5 no contact ever slides, except where its normal force is zero
  // (the floor binds: the pair is pulled apart, and no mu_stat holds it, friction.h). mu_kin > 0
  // would act on a released contact; none is released.
  ModelSpec spec;
  spec.mu_stat = std::numeric_limits<double>::infinity();
  spec.mu_kin = 1.0;
  spec.dt = 1e-3;
  const Params P = make_params(spec);
  Simulation sim(P, random_suspension(P, 11));
  long stuck = 0, released = 0;
  for (int k = 0; k < 1500; ++k) {
    sim.step();
    for (const Contact& c : sim.contacts()) {
      if (c.stuck) {
        ++stuck;
        ASSERT_TRUE(c.friction.allFinite()) << "step " << k;
      } else {
        ++released;
        ASSERT_EQ(c.F_N, 0.0) << "step " << k << ": a contact with a normal force slid";
      }
    }
    ASSERT_EQ(sim.diagnostics().kinetic_over_holding, 0) << "step " << k;
  }
  EXPECT_GT(stuck, 10000);  // the friction path was run (seen: 30109 contact-steps, all stuck)
  EXPECT_LE(released, stuck / 100);  // only floor-bound contacts may slide (seen: none)
}

TEST(Friction, KineticFrictionRepeatsAcrossThreadCountsAndARestart) {
  // The paper's Fig. 8 extreme (mu_stat, mu_kin) = (20, 200) with the Fig. 8 fibers, where most
  // released contacts carry more than their holding force: 1 and 2 threads give the same bits,
  // and so does a run rebuilt from its state half-way (what a resumed run does, after
  // forget_factorizations() at the checkpoint).
  ModelSpec spec;
  spec.theta_eq = 0.6;
  spec.phi_eq = 0.0;
  spec.mu_stat = 20.0;
  spec.mu_kin = 200.0;
  spec.dt = 1e-3;
  const Params P = make_params(spec);
  const int half = 400;
  Simulation one(P, random_suspension(P, 5), 1), two(P, random_suspension(P, 5), 2);
  int over_holding = 0, sliding = 0;
  for (int k = 0; k < half; ++k) {
    one.step();
    two.step();
    over_holding += one.diagnostics().kinetic_over_holding;
    sliding += one.diagnostics().sliding;
  }
  Simulation resumed(P, one.state(), 1);
  one.forget_factorizations();
  for (int k = 0; k < half; ++k) {
    one.step();
    two.step();
    resumed.step();
    over_holding += one.diagnostics().kinetic_over_holding;
    sliding += one.diagnostics().sliding;
  }
  auto bits = [](const State& s) {
    std::vector<double> v;
    for (const Vec3& r : s.r) v.insert(v.end(), {r.x(), r.y(), r.z()});
    for (const Quat& q : s.q) v.insert(v.end(), {q.w(), q.x(), q.y(), q.z()});
    return v;
  };
  EXPECT_EQ(bits(one.state()), bits(two.state()));
  EXPECT_EQ(bits(one.state()), bits(resumed.state()));
  // The regime was run: seen 254 of the 324 sliding contact-steps of `one` over their holding
  // force.
  EXPECT_GT(over_holding, 10);
  EXPECT_GT(sliding, over_holding);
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
