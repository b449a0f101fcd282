// Particle stress and specific viscosity (metrics/stress.h) against results obtained without it:
// Eshelby's rigid ellipsoidal inclusion for the free stresslet, Jeffery's closed-form orbit for
// the orbit average, Einstein's 5/2 phi, the reciprocal theorem for the rotation coupling, the
// analytic tension of a straight two-segment fiber, the centre virial of the drag, and DESIGN §5's
// pair form with Lees–Edwards images.
#include "metrics/stress.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "dynamics/hydrodynamics.h"
#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"
#include "test_util.h"

namespace flocsim {
namespace {

Mat3 shear_E() {
  Mat3 E = Mat3::Zero();
  E(0, 2) = E(2, 0) = 0.5;
  return E;
}

double max_abs(const Mat3& M) {
  return M.cwiseAbs().maxCoeff();
}

// ---- Independent stresslet: Eshelby's rigid inclusion ------------------------------------------
//
// Stokes flow past a rigid body is the incompressible (nu = 1/2) limit of elasticity past a rigid
// inclusion (velocity <-> displacement, eta0 <-> shear modulus). Eshelby (1957): an ellipsoid with
// uniform eigenstrain eps* in an infinite matrix strained by E has the constrained strain
// S_esh : eps* inside; a rigid inhomogeneity needs E + S_esh : eps* = 0 and carries the uniform
// stress -2 eta0 eps* (deviatoric), so its stresslet is S = -2 eta0 V_p eps*. The stress field
// is symmetric, so the body is torque-free: this is the force- and torque-free spheroid, and the
// rotation it takes is Jeffery's. With nu = 1/2 (Mura 1987, eq. 11.16):
//   S_iiii = 3/(4 pi) a_i^2 I_ii
//   S_iijj = 1/(4 pi) a_j^2 I_ij                  (i != j)
//   S_ijij = (a_i^2 + a_j^2)/(8 pi) I_ij          (i != j)
//   I_ij   = 2 pi a1 a2 a3 int_0^inf ds / ((a_i^2 + s)(a_j^2 + s) Delta(s))
//   Delta  = sqrt((a1^2 + s)(a2^2 + s)(a3^2 + s)),
// integrated here by the trapezoidal rule in u = ln s (analytic in a strip |Im u| < pi, so the
// error falls like exp(-2 pi^2 / h); with h = 0.05 it is far below round-off).
double ellipsoid_integral(const Vec3& ax, int i, int j) {
  const double u0 = std::log(ax.minCoeff() * ax.minCoeff()) - 45.0;
  const double u1 = std::log(ax.maxCoeff() * ax.maxCoeff()) + 30.0;
  const double h = 0.05;
  const int n = static_cast<int>(std::ceil((u1 - u0) / h));
  double sum = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double s = std::exp(u0 + k * h);
    const double delta = std::sqrt((ax[0] * ax[0] + s) * (ax[1] * ax[1] + s) * (ax[2] * ax[2] + s));
    const double f = s / ((ax[i] * ax[i] + s) * (ax[j] * ax[j] + s) * delta);
    sum += (k == 0 || k == n ? 0.5 : 1.0) * f;
  }
  return 2.0 * M_PI * ax[0] * ax[1] * ax[2] * h * sum;
}

// Stresslet of a free rigid spheroid, semi-axes a along p and c across, in the rate of strain E.
Mat3 eshelby_free_stresslet(double a, double c, const Vec3& p, const Mat3& E_lab) {
  const Vec3 ax(c, c, a);  // body frame: p = e3
  Mat3 I2;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) I2(i, j) = ellipsoid_integral(ax, i, j);
  const Mat3 R = Quat::FromTwoVectors(Vec3::UnitZ(), p).toRotationMatrix();
  const Mat3 E = R.transpose() * E_lab * R;

  // Diagonal block: eps^c_ii = sum_j S_iijj eps*_jj. Its columns sum to 1 (nu = 1/2), so a
  // traceless E gives a traceless eps*.
  Mat3 K;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      K(i, j) = i == j ? 3.0 / (4.0 * M_PI) * ax[i] * ax[i] * I2(i, i)
                       : 1.0 / (4.0 * M_PI) * ax[j] * ax[j] * I2(i, j);
  const Vec3 d = K.fullPivLu().solve(-E.diagonal());
  Mat3 eps = d.asDiagonal();
  // Off-diagonal: eps^c_ij = 2 S_ijij eps*_ij.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j)
        eps(i, j) = -E(i, j) / (2.0 * (ax[i] * ax[i] + ax[j] * ax[j]) / (8.0 * M_PI) * I2(i, j));
  const double V_p = 4.0 / 3.0 * M_PI * a * c * c;
  return R * (-2.0 * V_p * eps) * R.transpose();
}

// Jeffery's orbit in closed form: p = q/|q| with q' = (W + lambda E) q, which in the flow–gradient
// plane is q_x' = (1+lambda)/2 q_z, q_z' = -(1-lambda)/2 q_x (q_y constant), so
// q(t) = [cos(omega t) + sin(omega t)/omega B] q0, omega = r_e/(r_e^2 + 1) = 2 pi / T.
Vec3 jeffery_orbit(const Vec3& p0, double r_e, double t) {
  const double lambda = (r_e * r_e - 1.0) / (r_e * r_e + 1.0);
  const double omega = r_e / (r_e * r_e + 1.0);
  const double c = std::cos(omega * t), s = std::sin(omega * t) / omega;
  const Vec3 q(c * p0.x() + s * 0.5 * (1.0 + lambda) * p0.z(), p0.y(),
               c * p0.z() - s * 0.5 * (1.0 - lambda) * p0.x());
  return q.normalized();
}

Params rigid_fiber_params(double aspect_ratio, double r_e) {
  ModelSpec spec = test::single_fiber_spec();
  spec.segments = 1;
  spec.aspect_ratio = aspect_ratio;
  spec.equivalent_aspect_ratio = r_e;
  return make_params(spec);
}

State one_fiber(const Params& P, const Vec3& p) {
  State s;
  s.segments_per_fiber = P.N_seg;
  append_equilibrium_fiber(P, Vec3::Constant(P.box_side / 2),
                           Quat::FromTwoVectors(Vec3::UnitZ(), p), s);
  return s;
}

void set_axis(Simulation& sim, const Vec3& p) {
  sim.mutable_state().q[0] = Quat::FromTwoVectors(Vec3::UnitZ(), p);
}

const std::vector<Vec3>& test_orientations() {
  static const std::vector<Vec3> ps = {Vec3::UnitX(),
                                       Vec3::UnitY(),
                                       Vec3::UnitZ(),
                                       Vec3(1, 0, 1).normalized(),
                                       Vec3(1, 0, -1).normalized(),
                                       Vec3(0.3, -0.8, 0.5).normalized(),
                                       Vec3(-0.6, 0.2, 0.77).normalized()};
  return ps;
}

// ---- 1. Free stresslet = Eshelby

class FreeStresslet : public ::testing::TestWithParam<double> {};

TEST_P(FreeStresslet, MatchesEshelbyRigidInclusion) {
  // r_e = 1.15 and 1.16 sit either side of e = 1/2, where the code switches from the series to
  // the closed forms. Tolerance 1e-10 of the largest component: the quadrature is exact to
  // round-off, the closed forms lose at most 1/e^4 <= 16 ulps to cancellation.
  const double r_e = GetParam();
  const Params P = rigid_fiber_params(20.0, r_e);
  for (const Vec3& p : test_orientations()) {
    const Mat3 S = free_segment_stresslet(P, p);
    const Mat3 S_ref = eshelby_free_stresslet(P.l, P.l / r_e, p, shear_E());
    EXPECT_LE(max_abs(S - S_ref), 1e-10 * max_abs(S_ref))
        << "r_e " << r_e << " p " << p.transpose() << "\nS\n"
        << S << "\nEshelby\n"
        << S_ref;
    EXPECT_NEAR(S.trace(), 0.0, 4e-14 * max_abs(S_ref));  // traceless: seen 3.5e-16
  }
}

INSTANTIATE_TEST_SUITE_P(AspectRatios, FreeStresslet,
                         ::testing::Values(1.05, 1.15, 1.16, 3.0, 7.0, 50.0));

// ---- 2. Dilute rigid fibers over a Jeffery orbit

TEST(Stress, DiluteRigidFiberOrbitAverageMatchesEshelbyOnJefferyOrbit) {
  // One rigid fiber (N_seg = 1) alone in the box: eta_sp = n S_xz, n = 1/V. The orbit comes from
  // the closed form, the reference stresslet from Eshelby; the code gets p and solves w itself.
  const double r_e = 7.0;
  const Params P = rigid_fiber_params(10.0, r_e);
  const Vec3 p0 = Vec3(0.3, 0.8, 0.5).normalized();  // orbit off the flow–gradient plane
  Simulation sim(P, one_fiber(P, p0));
  const double T = jeffery_period(r_e);
  constexpr int kSamples = 600;  // periodic and analytic in t: the mean is exact to round-off
  double mean = 0.0, mean_ref = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const Vec3 p = jeffery_orbit(p0, r_e, T * k / kSamples);
    set_axis(sim, p);
    sim.evaluate();
    const double eta = specific_viscosity(particle_stress(sim));
    const double eta_ref =
        P.number_density * eshelby_free_stresslet(P.l, P.l / r_e, p, shear_E())(0, 2);
    mean += eta / kSamples;
    mean_ref += eta_ref / kSamples;
  }
  // Round-off of the stresslets' mean: seen 4.6e-16; 5e-14 is allowed.
  EXPECT_REL_NEAR(mean, mean_ref, 5e-14);
  // Record the intrinsic viscosity eta_sp / phi of this orbit.
  const double phi = P.number_density * 4.0 / 3.0 * M_PI * P.l * (P.l / r_e) * (P.l / r_e);
  EXPECT_GT(mean, 0.0);
  RecordProperty("intrinsic_viscosity_eta_sp_over_phi", std::to_string(mean / phi));
}

TEST(Stress, DiluteRigidFiberTimeAverageOverSimulatedOrbit) {
  // The same average from a simulated orbit (Heun, gammadot dt = 2e-3, one period), sampling the
  // stress after evaluate() at every step. Tolerance 1e-4: the period is not a whole number of
  // steps (end error <= dt/(2T) ~ 2e-5 of the swing of eta_sp about its mean) and Heun's phase
  // error over one period is ~1e-6 (jeffery_test). Observed: 7e-8.
  const double r_e = 7.0;
  ModelSpec spec = test::single_fiber_spec();
  spec.segments = 1;
  spec.aspect_ratio = 10.0;
  spec.equivalent_aspect_ratio = r_e;
  spec.integrator = Integrator::heun;
  spec.dt = 2e-3;
  const Params P = make_params(spec);
  const Vec3 p0 = Vec3(0.3, 0.8, 0.5).normalized();
  Simulation sim(P, one_fiber(P, p0));
  const double T = jeffery_period(r_e);
  const int steps = static_cast<int>(std::lround(T / spec.dt));
  double mean = 0.0;
  for (int k = 0; k < steps; ++k) {
    sim.evaluate();
    mean += specific_viscosity(particle_stress(sim)) / steps;
    sim.step();
  }
  double mean_ref = 0.0;
  constexpr int kSamples = 600;
  for (int k = 0; k < kSamples; ++k) {
    const Vec3 p = jeffery_orbit(p0, r_e, T * k / kSamples);
    mean_ref +=
        P.number_density * eshelby_free_stresslet(P.l, P.l / r_e, p, shear_E())(0, 2) / kSamples;
  }
  // The orbit integrated at gammadot dt against the exact orbit sampled 600 times: seen 6.9e-8;
  // 7e-6 is allowed.
  EXPECT_REL_NEAR(mean, mean_ref, 7e-6);
}

// ---- 3. Einstein

TEST(Stress, NearSphereGivesEinsteinViscosity) {
  // r_e = 1 + 1e-9: eta_sp = (5/2) phi, phi = n (4/3) pi a c^2, in every orientation. The shape
  // correction is O(e^2) = 2e-9; tolerance 1e-8.
  const double r_e = 1.0 + 1e-9;
  const Params P = rigid_fiber_params(4.0, r_e);
  Simulation sim(P, one_fiber(P, Vec3::UnitX()));
  const double c = P.l / r_e;
  const double phi = P.number_density * 4.0 / 3.0 * M_PI * P.l * c * c;
  for (const Vec3& p : test_orientations()) {
    set_axis(sim, p);
    sim.evaluate();
    const Mat3 sigma = particle_stress(sim);
    EXPECT_REL_NEAR(specific_viscosity(sigma), 2.5 * phi, 1e-8) << "p " << p.transpose();
    // A sphere's stresslet is (20/3) pi a^3 E: nothing but xz.
    Mat3 off = sigma;
    off(0, 2) = off(2, 0) = 0.0;
    EXPECT_LE(max_abs(off), 1e-8 * 2.5 * phi) << sigma;
  }
}

// ---- 4. Rotation coupling: reciprocal theorem

TEST(Stress, RotationCouplingIsTransposeOfStrainTorque) {
  // For any rate of strain E', E' : S_rot(w) = -(w - Omega_inf) . (8 pi a^3 YH p x (E' p)), the
  // torque on the body held in E' (hydrodynamics.h). S_rot = S(w) - S(Omega_inf) isolates the
  // coupling. Checked on the five traceless symmetric unit tensors; tolerance 1e-12 of the
  // largest product (a handful of roundings).
  const Params P = rigid_fiber_params(30.0, 7.0);
  SplitMix64 rng(5);
  const double a3 = P.l * P.l * P.l;
  std::vector<Mat3> basis(5, Mat3::Zero());
  basis[0](0, 0) = 1, basis[0](1, 1) = -1;
  basis[1](1, 1) = 1, basis[1](2, 2) = -1;
  basis[2](0, 1) = basis[2](1, 0) = 1;
  basis[3](0, 2) = basis[3](2, 0) = 1;
  basis[4](1, 2) = basis[4](2, 1) = 1;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 p = axis(rng.rotation());
    const Vec3 w(rng.normal(), rng.normal(), rng.normal());
    const Mat3 S_rot = segment_stresslet(P, p, w) - segment_stresslet(P, p, shear_vorticity());
    for (const Mat3& Eb : basis) {
      const double lhs = (Eb.array() * S_rot.array()).sum();
      const double rhs = -(w - shear_vorticity()).dot(8.0 * M_PI * a3 * P.res.YH * p.cross(Eb * p));
      EXPECT_NEAR(lhs, rhs, 4e-14 * (std::abs(rhs) + max_abs(S_rot)));  // seen 3.7e-16
    }
  }
}

// ---- 5. Joint forces

// Straight two-segment fiber (theta_eq = phi_eq = 0, no elastic torque) along p, centre at the
// box centre. By the symmetry a <-> b, w_a = w_b and the joint force X on a solves
//   along p:  X.p  = 6 pi l^2 XA (p.E.p)                                  (tension when > 0)
//   across:   X_perp = l (1 - YH/YC) (E p)_perp / (1/(6 pi l YA) + 1/(8 pi l YC)),
// from the force and torque balances of each segment and the joint velocity condition. Both
// segments carry the dipole l sym(p X^T), so sigma_joint V = 2 l sym(p X^T).
Mat3 two_segment_joint_dipole(const Params& P, const Vec3& p) {
  const double l = P.l;
  const Vec3 Ep = shear_E() * p;
  const Vec3 Ep_perp = Ep - p.dot(Ep) * p;
  const Vec3 X = 6.0 * M_PI * l * l * P.res.XA * p.dot(Ep) * p +
                 l * (1.0 - P.res.YH / P.res.YC) * Ep_perp /
                     (1.0 / (6.0 * M_PI * l * P.res.YA) + 1.0 / (8.0 * M_PI * l * P.res.YC));
  return l * (p * X.transpose() + X * p.transpose());
}

TEST(Stress, StraightTwoSegmentFiberJointTensionMatchesAnalyticForce) {
  ModelSpec spec = test::single_fiber_spec();
  spec.segments = 2;
  spec.aspect_ratio = 20.0;
  spec.theta_eq = 0.0;
  spec.phi_eq = 0.0;
  const Params P = make_params(spec);
  const double V = std::pow(P.box_side, 3);
  const Vec3 extension = Vec3(1, 0, 1).normalized(), compression = Vec3(1, 0, -1).normalized();
  for (const Vec3& p : {extension, compression, Vec3(0.3, -0.8, 0.5).normalized(),
                        Vec3(0.9, 0.1, 0.2).normalized()}) {
    Simulation sim(P, one_fiber(P, p));
    sim.evaluate();
    const ParticleStress t = particle_stress_terms(sim);
    const Mat3 expected = two_segment_joint_dipole(P, p);
    // The direct solve is exact to round-off, and to the drift target of a joint gap of ~1e-13
    // b: seen 1.6e-12; 2e-10 is allowed.
    EXPECT_LE(max_abs(t.joint * V - expected), 2e-10 * max_abs(expected))
        << "p " << p.transpose() << "\ncode\n"
        << t.joint * V << "\nanalytic\n"
        << expected;
  }
  // Signs: along the extensional axis the joint is in tension and raises the shear stress;
  // along the compressional axis it is in compression, with the same magnitude.
  Simulation ext(P, one_fiber(P, extension)), comp(P, one_fiber(P, compression));
  ext.evaluate();
  comp.evaluate();
  const Mat3 je = particle_stress_terms(ext).joint, jc = particle_stress_terms(comp).joint;
  EXPECT_GT(extension.dot(je * extension), 0.0);
  EXPECT_GT(je(0, 2), 0.0);
  EXPECT_LT(compression.dot(jc * compression), 0.0);
  // Both to round-off: seen 6.2e-16 and 1.5e-16; 100x that is allowed.
  EXPECT_REL_NEAR(compression.dot(jc * compression), -extension.dot(je * extension), 6e-14);
  const double pure_tension = 6.0 * M_PI * std::pow(P.l, 3) * P.res.XA / V;
  EXPECT_REL_NEAR(extension.dot(je * extension), pure_tension, 2e-14);
}

TEST(Stress, DeformedFiberJointDipolesEqualCentreVirialOfDrag) {
  // A paper fiber (5 segments, theta_eq 0.8, phi_eq 0.7) placed in a different shape (theta 0.3,
  // phi -0.4) so that bending and twisting couples act, alone in its box. Force balance makes
  // the joint dipoles at the segment ends equal to the centre virial of the drag,
  // (1/V) sum sym(r F_hyd^T) = -(1/V) sum_pairs sym((r_i - r_j) X^T), with F_hyd from
  // hydrodynamic_load at the solved velocities; the couples enter neither. Tolerance 1e-9: r ~ the
  // box centre, so the sum cancels ~L/side of its terms.
  ModelSpec spec = test::single_fiber_spec();
  const Params P = make_params(spec);
  ModelSpec shape = spec;
  shape.theta_eq = 0.3;
  shape.phi_eq = -0.4;
  State s;
  s.segments_per_fiber = P.N_seg;
  append_equilibrium_fiber(make_params(shape), Vec3::Constant(P.box_side / 2),
                           Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())), s);
  Simulation sim(P, s);
  sim.evaluate();
  ASSERT_TRUE(sim.contacts().empty());
  double elastic = 0.0;
  for (const Vec6& f : sim.loads().elastic) elastic = std::max(elastic, f.norm());
  ASSERT_GT(elastic, 0.0);

  Mat3 virial = Mat3::Zero();
  for (int i = 0; i < sim.state().segments(); ++i) {
    const Vec3 r = sim.state().r[i];
    const Vec3 F = hydrodynamic_load(P, r, axis(sim.state().q[i]), sim.velocities()[i]).head<3>();
    virial += 0.5 * (r * F.transpose() + F * r.transpose());
  }
  virial /= std::pow(P.box_side, 3);
  const ParticleStress t = particle_stress_terms(sim);
  // Round-off of the two sums: seen 1.5e-15; 2e-13 is allowed.
  EXPECT_LE(max_abs(t.joint - virial), 2e-13 * max_abs(virial)) << t.joint << "\n\n" << virial;
  EXPECT_EQ(max_abs(t.contact) + max_abs(t.friction), 0.0);
}

// ---- 6. Suspensions

TEST(Stress, RandomSuspensionStressIsSymmetric) {
  // Every term is a stresslet or sym(.): symmetric to the last bit (a + b == b + a).
  ModelSpec spec;
  spec.fibers = 20;
  spec.box = 1.5;
  const Params P = make_params(spec);
  Simulation sim(P, random_suspension(P, 3));
  sim.evaluate();
  const Mat3 sigma = particle_stress(sim);
  EXPECT_EQ(max_abs(sigma - sigma.transpose()), 0.0) << sigma;
  // V sigma_p : E_inf = V eta_sp is the dissipation plus the rate of release of stored energy,
  // and fibers at their rest shape store none (few contacts at insertion).
  EXPECT_GT(specific_viscosity(sigma), 0.0);
}

TEST(Stress, SuspensionDipolesEqualPairFormWithLeesEdwardsImages) {
  // DESIGN §5's form -(1/V) sum_pairs sym((r_i - r_j) F_ij^T), with r_i - r_j the Lees–Edwards
  // minimum image, F_ij = -F_N n + friction for contacts and the joint force X (multipliers of
  // the joint rows) for joints, built here from the centres. A dense suspension (nL^3 = 24)
  // sheared to strain 0.04, so that the z images are shifted by 3.6 b, with static and sliding
  // friction. Tolerance 1e-9 of each term: contact points coincide by construction; joint gaps
  // are round-off. (Ignoring the image shift would be off by ~3.6 b / 10 b.)
  ModelSpec spec;
  spec.segments = 3;
  spec.aspect_ratio = 30.0;
  spec.fibers = 80;
  spec.box = 1.5;
  spec.mu_stat = 0.5;
  spec.mu_kin = 0.3;
  const Params P = make_params(spec);
  Simulation sim(P, random_suspension(P, 11));
  for (int k = 0; k < 200; ++k) sim.step();
  sim.evaluate();
  ASSERT_GT(sim.diagnostics().contacts, 0);
  ASSERT_GT(sim.box().offset, 3.0);

  const LeesEdwardsBox box = sim.box();
  const State& st = sim.state();
  const double V = std::pow(P.box_side, 3);
  Mat3 joint = Mat3::Zero(), contact = Mat3::Zero(), friction = Mat3::Zero();
  auto dipole = [](const Vec3& d, const Vec3& F) -> Mat3 {
    return -0.5 * (d * F.transpose() + F * d.transpose());
  };
  int across_z = 0;
  for (const Contact& c : sim.contacts()) {
    int nz = 0;
    const Vec3 d = box.minimum_image(st.r[c.seg_a] - st.r[c.seg_b], &nz);
    across_z += nz != 0;
    contact += dipole(d, -c.F_N * c.n);
    friction += dipole(d, c.friction);
  }
  const int rpj = rows_per_joint(P);
  int joint_index = 0;
  for (int f = 0; f < st.fibers(); ++f)
    for (int i = st.first_segment(f); i + 1 < st.first_segment(f) + P.N_seg; ++i, ++joint_index) {
      const double* lam = &sim.multipliers()[static_cast<std::size_t>(joint_index) * rpj];
      joint += dipole(st.r[i] - st.r[i + 1], Vec3(lam[0], lam[1], lam[2]));
    }
  joint /= V;
  contact /= V;
  friction /= V;

  const ParticleStress t = particle_stress_terms(sim);
  // The same sums in another order: round-off, seen <= 4.2e-16 of each term; 5e-14 is allowed.
  EXPECT_LE(max_abs(t.joint - joint), 5e-14 * max_abs(joint));
  EXPECT_LE(max_abs(t.contact - contact), 5e-14 * max_abs(contact));
  EXPECT_LE(max_abs(t.friction - friction), 5e-14 * std::max(max_abs(friction), 1e-300));
  EXPECT_GT(across_z, 0);
  RecordProperty("contacts", sim.diagnostics().contacts);
  RecordProperty("contacts_across_z", across_z);
  RecordProperty("stuck", sim.diagnostics().stuck);
  RecordProperty("sliding", sim.diagnostics().sliding);
  const Mat3 sigma = t.total();
  EXPECT_EQ(max_abs(sigma - sigma.transpose()), 0.0);
}

}  // namespace
}  // namespace flocsim
