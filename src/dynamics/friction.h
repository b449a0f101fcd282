// Static and kinetic friction (Eqs. 6–7; DESIGN §4.6).
//
// Every contact starts a step stuck: two rows t_m . du = 0 (m = 1, 2) hold the tangential
// relative velocity du = u_b - u_a at the contact point to zero, their multipliers being the
// friction force. After the solve a contact with |F_fric| > mu_stat |F_N| is released and slides
// for the rest of the step; the cluster is solved again until the stuck set is consistent, so
// every contact still stuck satisfies |F_fric| <= mu_stat |F_N|. mu_stat = inf: no contact is
// released, except one whose normal force is zero (the normal floor binds, README.md), which no
// finite mu_stat holds either.
//
// A released contact carries the kinetic force of Eq. 7, exactly mu_kin |F_N| on a along a unit
// direction e, minus on b. F_N is the normal force (with its implicit increment) of the solve
// that released the contact, or the floor if that binds later in the step (README.md), and is
// kept for the step's remaining passes. Where the mobility couples the contact's tangential and
// normal motion (the friction's torque about a segment's centre), re-reading F_N after each pass
// is a fixed-point iteration F_N -> mu_kin |F_N| -> F_N whose gain, ~mu_kin |n.W e| /
// (n.W n + 1/(k dt)) with W the contact mobility, grows with mu_kin (-0.16 for the pressed pair
// of the friction tests at mu_kin = 100, not converged to 1e-6 in kMaxDirectionPasses); above 1
// no consistent F_N exists (Painleve's paradox of Coulomb friction) and the passes would
// diverge. The contact's normal row still ends the step at the force the friction leaves it.
// The static force at release, F_s, is the force that held the contact stuck: |F_s| = S, the
// holding force, and d0 = F_s / S the direction of impending slip (where b's contact point would
// move relative to a's without friction). The first re-solve takes e = d0. A solve that changed
// no row (no release, no Newton pass on a normal row, no floor) re-aims e along its solved slip du
// while du . d0 > 0, and keeps e otherwise, in at most kMaxDirectionPasses such passes; so the
// rows settle at fixed directions before each re-aim.
// With a scalar contact mobility W (du = du_free - W F) the two regimes are:
//   mu_kin |F_N| < S: the self-consistent sliding solution du = W (S - mu_kin |F_N|) d0 exists,
//     du stays along d0, and the passes converge to e = du/|du| where the mobility is
//     anisotropic too, for a lone sliding contact; several coupled sliding contacts of a
//     forming network can still turn by 40-150 deg in the last pass the bound allows, and keep
//     that direction (bench/README.md, "Kinetic forces re-aimed after the rows settle").
//   mu_kin |F_N| > S: there is none in inertialess dynamics. The full force along d0 reverses
//     the slip within the step, du = -W (mu_kin |F_N| - S) d0, and re-aiming along the reversed
//     slip would flip it back on every pass; the rule keeps e = d0 (Eq. 7 with du the impending
//     slip), so the contact slides backwards while the friction does work on the pair instead of
//     dissipating it, bounded by mu_kin |F_N|. The step counts these contacts
//     (StepDiagnostics::kinetic_over_holding). Since a release means S > mu_stat |F_N| with the
//     same F_N, this regime needs mu_kin > mu_stat. At the paper's (mu_stat, mu_kin) = (20, 200)
//     with the Fig. 8 fibers (nL^3 = 20, 1.5 L box) most released contacts are in it, and the
//     reversed slips, ~1e3-1e4 b gammadot, close gaps to h = -1.7 b (axes 0.3 b apart) within
//     strain 3, at gammadot dt = 1e-3 and 2e-4 alike; at (20, 0) and (20, 20) h stays > -0.06 b
//     and speeds at the flow's. The only self-consistent inertialess alternative is to hold such
//     a contact stuck (F = F_s, the set-valued Coulomb law: at zero slip the force may be
//     anything up to max(mu_stat, mu_kin) |F_N|), which does not carry mu_kin |F_N|. That is
//     contact.kinetic_law = "no_reversal" (params.h): a contact is released only above
//     max(mu_stat, mu_kin) |F_N|, and then slides with mu_kin |F_N| < S, so the regime above
//     never arises. The contact stays a constraint (its rows kept) while it holds, so it keeps
//     holding when the step's later passes release its neighbours. (Carrying S as a known force
//     instead, the contact's slip would follow every later release in its cluster, unchecked:
//     at (20, 200) a joint opened so at strain 4.5.) The law at (mu_stat, mu_kin) is then the
//     default law at (max(mu_stat, mu_kin), mu_kin), step for step. It does nothing for the
//     contacts that do slide: where their gain (above) passes 1, F_N grows from step to step
//     through the friction's torque (the 160-fiber (20, 200) run stops so at strain 10 at
//     gammadot dt = 1e-3, and goes on at 5e-4, where the gain's 1/(k dt) is twice as large,
//     to strain 1382.8; README.md, Friction).
// The direction depends only on the cluster's own solves, so results stay the same on any thread
// count, and nothing of it outlives the step (a resumed run repeats it).
#pragma once

#include <vector>

#include "dynamics/box.h"
#include "dynamics/constraints.h"
#include "dynamics/contacts.h"

namespace flocsim {

// Bound on the passes of a cluster's solve that re-aim the kinetic-friction direction of its
// sliding contacts, each after a solve that changed no row (the stuck -> sliding changes always
// terminate: a released contact stays released for the step).
inline constexpr int kMaxDirectionPasses = 4;

// Relative compliance of the stuck-contact rows (see ConstraintRow): a stuck contact slips at
// 1e-9 of the velocity its friction force alone would give a segment — far below any physical
// slip, yet it keeps over-determined clusters (many contacts between two fibers) well posed.
inline constexpr double kStuckContactCompliance = 1e-9;

// Two rows of Eq. 6 for a stuck contact. The image velocity of b across `c.nz` z faces enters
// the target: t . (J V) = -t . u_image.
void append_stuck_contact_rows(const Contact& c, const LeesEdwardsBox& box,
                               std::vector<ConstraintRow>& rows);

// The compliant normal row of a contact with stiffness c.k > 0 (contacts.h).
void append_normal_contact_row(const Contact& c, const LeesEdwardsBox& box, double dt,
                               std::vector<ConstraintRow>& rows);

// Friction force on a carried by the two rows of a stuck contact.
Vec3 static_friction_force(const ConstraintRow& t1, const ConstraintRow& t2, double lambda1,
                           double lambda2);

// The Coulomb bound mu_stat |F_N| of a stuck contact; 0 where F_N = 0, also for mu_stat = inf.
double static_friction_limit(double mu_stat, double F_N);

// Sliding friction on a: mu_kin |F_N| along `direction` (zero when the direction vanishes).
Vec3 kinetic_friction_force(double mu_kin, double F_N, const Vec3& direction);

// Unit direction of the kinetic force for the next pass (see the top): along the solved slip
// `slip` where it has a positive component along `impending` (the static force at release), else
// `current`.
Vec3 kinetic_friction_direction(const Vec3& impending, const Vec3& slip, const Vec3& current);

// Adds the friction force of `c` (c.friction on a at G_a, its opposite on b at G_b).
void add_friction_load(const Contact& c, std::vector<Vec6>& loads);

}  // namespace flocsim
