// Polydisperse suspensions ([classes]): class counts, the checks of a distribution, the state's
// layout of fibers of different lengths, and fibers of a class moving as the same fibers of a
// monodisperse run.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dynamics/elastic.h"
#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"
#include "model/params.h"
#include "model/state.h"

namespace flocsim {
namespace {

ModelSpec bimodal_spec() {
  ModelSpec s;  // the Fig. 3(a) fiber as the reference: l = 15 b, S_eff 0.05 at L = 150 b
  s.class_fraction = {0.5, 0.5};
  s.class_segments = {3, 7};
  s.box = 2.0;
  return s;
}

TEST(Classes, CountsAreWithinOneFiberOfTheirSharesAndFollowInClassOrder) {
  const std::vector<double> fractions = {0.3, 0.45, 0.25};
  for (int fibers : {1, 2, 3, 7, 10, 37, 160, 1001}) {
    ModelSpec s;
    s.fibers = fibers;
    s.box = 3.0;
    s.class_fraction = fractions;
    s.class_segments = {2, 5, 9};
    const Params P = make_params(s);
    ASSERT_EQ(P.classes.size(), 3u);
    int total = 0, first = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const FiberClass& c = P.classes[k];
      EXPECT_LT(std::abs(c.count - fractions[k] * fibers), 1.0) << fibers << " fibers, class " << k;
      EXPECT_EQ(c.first_fiber, first);
      for (int f = c.first_fiber; f < c.first_fiber + c.count; ++f) {
        EXPECT_EQ(P.fiber_class[f], static_cast<int>(k));
        EXPECT_EQ(P.fiber(f).N_seg, s.class_segments[k]);
      }
      first += c.count;
      total += c.count * c.N_seg;
    }
    EXPECT_EQ(first, fibers);
    EXPECT_EQ(P.total_segments(), total);
  }
}

TEST(Classes, LengthsStiffnessAndShapesOfEachClass) {
  // Without classes.stiffness every class has the reference's E_Y I: S_eff scales as 1/L^4.
  const Params P = make_params(bimodal_spec());
  ASSERT_TRUE(P.polydisperse());
  const FiberClass &shorter = P.classes[0], &longer = P.classes[1];
  EXPECT_DOUBLE_EQ(shorter.L, 2.0 * 15.0 * 3);
  EXPECT_DOUBLE_EQ(longer.L, 2.0 * 15.0 * 7);
  EXPECT_DOUBLE_EQ(P.L, 0.5 * 90.0 + 0.5 * 210.0);  // number-mean length: that of N_seg 5
  EXPECT_DOUBLE_EQ(P.box_side, 2.0 * P.L);
  EXPECT_EQ(P.N_fib, 160);
  EXPECT_EQ(describe_fibers(P), "160 fibers (80 x 3 and 80 x 7 segments)");
  EXPECT_EQ(describe_fibers(make_params(ModelSpec{})), "68 fibers x 5 segments");
  EXPECT_DOUBLE_EQ(shorter.EI, 0.05 * std::pow(150.0, 4));
  EXPECT_DOUBLE_EQ(longer.EI, shorter.EI);
  EXPECT_NEAR(shorter.stiffness, 0.05 * std::pow(150.0 / 90.0, 4), 1e-15);
  EXPECT_DOUBLE_EQ(shorter.kappa_b, shorter.EI / (2.0 * 15.0));
  EXPECT_DOUBLE_EQ(shorter.kappa_t, 0.67 * shorter.kappa_b);
  EXPECT_DOUBLE_EQ(longer.theta_eq, 0.8);

  // With classes.stiffness, S_eff is each class's by its own length.
  ModelSpec s = bimodal_spec();
  s.class_stiffness = {1.0, 4.0};
  s.class_theta_eq = {0.2, 0.0};
  s.class_phi_eq = {0.0, -0.5};
  const Params Q = make_params(s);
  EXPECT_DOUBLE_EQ(Q.classes[1].EI, 4.0 * std::pow(210.0, 4));
  EXPECT_DOUBLE_EQ(Q.classes[1].stiffness, 4.0);
  EXPECT_DOUBLE_EQ(Q.classes[0].theta_eq, 0.2);
  EXPECT_DOUBLE_EQ(Q.classes[1].phi_eq, -0.5);
}

// The key that make_params() names for a bad [classes].
std::string refused_key(const ModelSpec& s) {
  try {
    make_params(s);
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find(e.key()), std::string::npos);
    return e.key();
  }
  return "accepted";
}

TEST(Classes, BadDistributionsAreRefusedNamingTheKey) {
  ModelSpec s = bimodal_spec();
  s.class_fraction = {0.5, 0.4};  // sums to 0.9
  EXPECT_EQ(refused_key(s), "classes.fraction");
  s.class_fraction = {1.2, -0.2};
  EXPECT_EQ(refused_key(s), "classes.fraction");
  s.class_fraction = {1.0};  // one class is [fiber] itself
  s.class_segments = {3};
  EXPECT_EQ(refused_key(s), "classes.fraction");
  s = bimodal_spec();
  s.class_segments = {-3, 7};  // a negative length
  EXPECT_EQ(refused_key(s), "classes.segments");
  s.class_segments = {0, 7};
  EXPECT_EQ(refused_key(s), "classes.segments");
  s.class_segments = {3, 7, 9};  // three values for two classes
  EXPECT_EQ(refused_key(s), "classes.segments");
  s = bimodal_spec();
  s.class_stiffness = {0.1, -1.0};
  EXPECT_EQ(refused_key(s), "classes.stiffness");
  s = bimodal_spec();
  s.class_theta_eq = {0.2, 4.0};
  EXPECT_EQ(refused_key(s), "classes.theta_eq");
  s = ModelSpec{};
  s.class_segments = {3, 7};  // lengths without fractions
  EXPECT_EQ(refused_key(s), "classes.segments");
  EXPECT_EQ(refused_key(bimodal_spec()), "accepted");
}

TEST(StateLayout, FibersOfDifferentLengthsAndTheUniformCase) {
  State s;
  s.set_fiber_lengths(std::vector<int>{3, 7, 1});
  s.r.resize(11);
  EXPECT_FALSE(s.uniform());
  EXPECT_EQ(s.fibers(), 3);
  EXPECT_EQ(s.first_segment(1), 3);
  EXPECT_EQ(s.end_segment(1), 10);
  EXPECT_EQ(s.segments_of(2), 1);
  EXPECT_EQ(s.fiber_of(9), 1);
  EXPECT_EQ(s.fiber_of(10), 2);
  EXPECT_EQ(s.joints_before(2), 3 - 1 + 7 - 1);
  EXPECT_EQ(s.fiber_lengths(), (std::vector<int>{3, 7, 1}));
  State u;
  u.set_fiber_lengths(std::vector<int>{4, 4});
  EXPECT_TRUE(u.uniform());
  EXPECT_EQ(u.segments_per_fiber, 4);
  EXPECT_TRUE(u.fiber_start.empty());
  EXPECT_FALSE(u.same_layout(s));
}

TEST(Classes, RandomPlacementGivesEachFiberItsClassShape) {
  ModelSpec spec = bimodal_spec();
  spec.fibers = 12;
  spec.class_theta_eq = {0.3, 1.0};
  const Params P = make_params(spec);
  const State s = random_suspension(P, 7);
  ASSERT_EQ(s.fiber_lengths(), P.fiber_lengths());
  EXPECT_LT(max_joint_gap(P, s), 1e-9);
  EXPECT_LT(bending_energy(P, s), 1e-12 * P.classes[0].kappa_b);  // every fiber at rest
}

// Each fiber of a polydisperse run, far from the others in a quiescent fluid, moves exactly as
// the same fiber alone in a monodisperse run of its length, stiffness and shape: its joint rows
// and elastic loads come from its own class.
TEST(Classes, AFiberOfAClassRelaxesAsTheSameFiberAlone) {
  ModelSpec spec = bimodal_spec();
  spec.fibers = 2;
  spec.box = 4.0;
  spec.shear_rate = 0.0;
  spec.mu_stat = 0.0;
  spec.dt = 2e-4;
  spec.class_stiffness = {0.05, 0.02};
  spec.class_theta_eq = {0.3, 1.0};
  spec.class_phi_eq = {0.0, 0.4};
  const Params P = make_params(spec);
  const Quat start(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()));
  const double side = P.box_side;
  const std::vector<Vec3> centres = {Vec3(0.25, 0.25, 0.25) * side, Vec3(0.7, 0.7, 0.7) * side};

  // Both start straight (theta 0), each then bends towards its own class's shape.
  State mixed;
  mixed.set_fiber_lengths(P.fiber_lengths());
  for (int f = 0; f < 2; ++f) {
    FiberClass straight = P.classes[f];
    straight.theta_eq = straight.phi_eq = 0.0;
    append_equilibrium_fiber(P, straight, centres[f], start, mixed);
  }
  // Steps gentle enough that neither fiber's steps are split (a split step of one fiber would
  // split the other's too, where its run alone would not be).
  Simulation poly(P, mixed);
  constexpr int kSteps = 1000;
  for (int k = 0; k < kSteps; ++k) {
    poly.step();
    ASSERT_EQ(poly.diagnostics().substeps, 1) << "step " << k;
    ASSERT_EQ(poly.diagnostics().retries, 0) << "step " << k;
  }

  for (int f = 0; f < 2; ++f) {
    const FiberClass& c = P.classes[f];
    ModelSpec alone = spec;
    alone.class_fraction.clear();
    alone.class_segments.clear();
    alone.class_stiffness.clear();
    alone.class_theta_eq.clear();
    alone.class_phi_eq.clear();
    alone.fibers = 1;
    alone.segments = c.N_seg;
    alone.aspect_ratio = P.l * c.N_seg;  // the same segment half-length
    alone.stiffness = c.stiffness;
    alone.theta_eq = c.theta_eq;
    alone.phi_eq = c.phi_eq;
    alone.box = side / (2.0 * P.l * c.N_seg);  // the same box side
    const Params A = make_params(alone);
    ASSERT_DOUBLE_EQ(A.l, P.l);
    ASSERT_DOUBLE_EQ(A.kappa_b, c.kappa_b);
    State single;
    single.segments_per_fiber = c.N_seg;
    FiberClass straight = A.classes[0];
    straight.theta_eq = straight.phi_eq = 0.0;
    append_equilibrium_fiber(A, straight, centres[f], start, single);
    Simulation mono(A, single);
    for (int k = 0; k < kSteps; ++k) {
      mono.step();
      ASSERT_EQ(mono.diagnostics().substeps, 1);
    }
    // The same arithmetic in the same order: equal to round-off (1e-12 of the box side).
    for (int i = 0; i < c.N_seg; ++i) {
      const int j = poly.state().first_segment(f) + i;
      EXPECT_LT((poly.state().r[j] - mono.state().r[i]).norm(), 1e-12 * side) << f << " " << i;
      EXPECT_LT(poly.state().q[j].angularDistance(mono.state().q[i]), 1e-12) << f << " " << i;
    }
    // And it has bent most of the way to its own class's angle (not the other class's).
    const Quat q_eq = equilibrium_rotation(c.theta_eq, c.phi_eq);
    const int first = poly.state().first_segment(f);
    const double deviation =
        joint_deviation(poly.state().q[first], poly.state().q[first + 1], q_eq).norm();
    EXPECT_LT(deviation, 0.5 * std::abs(c.theta_eq)) << "class " << f;
  }
}

}  // namespace
}  // namespace flocsim
