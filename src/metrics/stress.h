// Particle stress sigma_p and specific viscosity eta_sp (DESIGN §5; Batchelor 1970).
//
// Units: sigma_p in eta0 gammadot, stresslets in eta0 gammadot b^3 (b = 1, gammadot = 1, eta0 = 1).
// Axes: x flow, y vorticity, z gradient; eta_sp = sigma_p,xz / (eta0 gammadot).
//
// ---- What is computed -------------------------------------------------------------------------
//
//   sigma_p = (1/V) sum_alpha [ S_alpha + sum_{c on alpha} sym(G_c F_c^T) ]                  (A)
//
// over every segment alpha: S_alpha its hydrodynamic stresslet (below), and for every point force
// F_c that is not hydrodynamic and acts on it at G_c from its centre: the joint force X at
// G = +l p (on seg_a) and -X at G = -l p (on seg_b); contact normal force -F_N n at G_a, +F_N n
// at G_b; friction (static or kinetic) c.friction at G_a, -c.friction at G_b. V = box_side^3.
// Pure couples (bending, twisting, pin-hinge rows) add no term. sigma_p is symmetric by
// construction: every term is a stresslet or sym(.) (the antisymmetric part cancels, see 2).
// The force dipoles keep their trace (a particle pressure); S is traceless.
//
// ---- Derivation -------------------------------------------------------------------------------
//
// 1. Bulk stress. The suspension is Stokes flow with inertialess rigid bodies (the segments).
//    Averaged over V, <sigma> = -<p> I + 2 eta0 <e>_fluid + (1/V) sum_alpha int_{V_alpha} sigma dV,
//    and since e = 0 inside a rigid body, 2 eta0 <e>_fluid = 2 eta0 E_inf: the particle stress is
//    sigma_p = (1/V) sum_alpha int_{V_alpha} sigma dV. Inside body alpha, div sigma = 0 except at
//    the points x_c = r_alpha + G_c where the other bodies push on it, so
//        int_{V_alpha} sigma dV = oint x (sigma.n)^T dA + sum_c x_c F_c^T.
//    Split x = r_alpha + (x - r_alpha). The fluid traction gives r F_hyd^T + [S + A(T_hyd)]: its
//    first moment about the centre is the stresslet S (symmetric, traceless) plus an
//    antisymmetric part carrying the hydrodynamic torque. The point loads give
//    r F_ext^T + sum_c G_c F_c^T, and couples add only antisymmetric parts. Force balance
//    F_hyd + F_ext = 0 removes every r term (so (A) needs neither an origin nor periodic images);
//    torque balance T_hyd + sum_c G_c x F_c + couples = 0 cancels the antisymmetric parts. What is
//    left is (A). Hence torques need no term of their own: a couple has no symmetric first moment.
//    They act through the forces and rotations they cause.
//
// 2. Pair form (the form DESIGN §5 states). A force F_ij on i from j acts on j as -F_ij at the
//    same physical point, r_i + G_i = r_j' + G_j, r_j' the image of j next to i. Summing (A) over
//    both partners: sym(G_i F_ij^T) - sym(G_j F_ij^T) = -sym((r_i - r_j') F_ij^T), so
//        sigma_p = (1/V) [ sum_i S_i - sum_pairs sym((r_i - r_j) F_ij^T) ]
//    with r the segment centres, r_i - r_j the Lees–Edwards minimum image and F_ij every joint,
//    contact and friction force on i from j. The minus sign is the right one: a joint in tension
//    pulls i towards j, (r_i - r_j).F_ij < 0, and adds positive stress along the fiber. For
//    contacts the two forms agree exactly (G_a, G_b end at one point); for joints they differ by
//    sym(g X^T)/V, g the joint gap left by the drift correction. (A) is used: each segment's own
//    end point, no image bookkeeping.
//
// 3. Stresslet of an isolated spheroid (Kim & Karrila 1991, ch. 3; semi-axes a = l along p and
//    c = l/r_e; e, Lg as in hydrodynamics.h). Resistance form, with E = E_inf, D = Omega_inf - w:
//        S = (20/3) pi eta0 a^3 [XM d0 + YM d1 + ZM d2] : E
//            + 4 pi eta0 a^3 YH [ (D x p) p^T + p (D x p)^T ]
//    d0:E = (3/2)(pp - I/3)(p.E.p)
//    d1:E = p(Ep)^T + (Ep)p^T - 2 (p.E.p) pp
//    d2:E = E + (1/2)(I + pp)(p.E.p) - p(Ep)^T - (Ep)p^T      (d0 + d1 + d2 = 1 on traceless E)
//    XM = (8/15) e^5 / [(3 - e^2) Lg - 6e]
//    YM = (4/5) e^5 [2e(1 - 2e^2) - (1 - e^2) Lg]
//         / { [2e(2e^2 - 3) + 3(1 - e^2) Lg] [-2e + (1 + e^2) Lg] }
//    ZM = (16/5) e^5 (1 - e^2) / [3(1 - e^2)^2 Lg - 2e(3 - 5e^2)]
//    Each -> 1 as e -> 0: a sphere gives S = (20/3) pi a^3 E, Einstein's eta_sp = (5/2) phi.
//    The rotation coupling is the transpose of the torque coupling of hydrodynamics.h,
//    T = ... + H~:E with H~:E = 8 pi a^3 YH p x (E p). The reciprocal theorem between the body
//    held in E and the body rotating at w in quiescent fluid gives, for every E,
//        (w - Omega_inf) . (H~:E) = -E : S_rot,   i.e.   S_rot = H~^T (Omega_inf - w),
//    the YH term above (the grand resistance matrix is symmetric). The slip U_inf(r) - v does not
//    enter: a body with a centre of symmetry has no force–stresslet coupling. Equivalently, with
//    T_nh = -T_hyd the non-hydrodynamic torque on the segment (joints, contacts, friction,
//    bending),
//        D = -(YH/YC) p x (E p) - C^-1 T_nh,   S = S_free(p) - H~^T C^-1 T_nh:
//    the stresslet of the force- and torque-free (Jeffery-rotating) spheroid plus the part driven
//    by the torque the neighbours apply. Here w is the segment's solved angular velocity, so (A)
//    covers free, hinged and stuck segments alike.
//
// ---- Use --------------------------------------------------------------------------------------
//
// The inputs must belong to one configuration: call right after Simulation::evaluate(). After
// step() the state has moved on while velocities(), multipliers() and contacts() still describe
// the configuration that was evaluated (for Heun, velocities() is the mean of two stages).
//
// Validated in tests/metrics/stress_test.cpp: free stresslet against Eshelby's rigid ellipsoidal
// inclusion (independent quadrature), Jeffery-orbit averages of eta_sp for dilute rigid fibers,
// the Einstein limit, the reciprocal theorem for the rotation coupling, the analytic joint tension
// of a straight two-segment fiber, the centre virial of the drag of a deformed fiber, and the
// pair form with Lees–Edwards images in a suspension with contacts and friction.
#pragma once

#include <span>

#include "dynamics/constraints.h"
#include "dynamics/contacts.h"
#include "dynamics/simulation.h"
#include "model/params.h"
#include "model/state.h"

namespace flocsim {

// Stresslet resistance functions of a prolate spheroid of aspect ratio r_e >= 1 (1 = sphere).
// Closed forms for e >= 1/2; below, their Taylor series in e^2 (the closed forms cancel to e^5).
struct StressletFunctions {
  double XM, YM, ZM;
};
StressletFunctions spheroid_stresslet_functions(double r_e);

// Hydrodynamic stresslet of one segment with axis p and angular velocity w in the ambient shear
// (scaled by spec.shear_rate) [eta0 gammadot b^3].
Mat3 segment_stresslet(const Params& P, const StressletFunctions& M, const Vec3& p, const Vec3& w);
Mat3 segment_stresslet(const Params& P, const Vec3& p, const Vec3& w);

// Stresslet of a force- and torque-free segment (w = Jeffery's rate).
Mat3 free_segment_stresslet(const Params& P, const Vec3& p);

// sigma_p by term [eta0 gammadot]; each already divided by V.
struct ParticleStress {
  Mat3 stresslet = Mat3::Zero();  // (1/V) sum S_alpha
  Mat3 joint = Mat3::Zero();      // joint forces X (ball-joint rows; pin rows are couples)
  Mat3 contact = Mat3::Zero();    // normal repulsion / attraction
  Mat3 friction = Mat3::Zero();   // static and kinetic friction
  Mat3 total() const { return stresslet + joint + contact + friction; }
};

// Form (A) from the pieces of one evaluated configuration: velocities per segment (v, w); rows and
// multipliers with the joint rows first (rows_per_joint(P) per joint, fiber by fiber); contacts.
// Throws std::invalid_argument when the sizes do not fit the state.
ParticleStress particle_stress_terms(const Params& P, const State& s,
                                     std::span<const Vec6> velocities,
                                     std::span<const ConstraintRow> rows,
                                     std::span<const double> multipliers,
                                     std::span<const Contact> contacts);
ParticleStress particle_stress_terms(const Simulation& sim);

// sigma_p of the configuration last evaluated by `sim` [eta0 gammadot].
Mat3 particle_stress(const Simulation& sim);

// eta_sp = sigma_p,xz / (eta0 gammadot) (x flow, z gradient).
inline double specific_viscosity(const Mat3& sigma_p) {
  return sigma_p(0, 2);
}

}  // namespace flocsim
