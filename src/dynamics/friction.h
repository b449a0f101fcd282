// Static and kinetic friction (Eqs. 6–7; DESIGN §4.6).
//
// Every contact starts a step stuck: two rows t_m . du = 0 (m = 1, 2) hold the tangential
// relative velocity du = u_b - u_a at the contact point to zero, their multipliers being the
// friction force. After the solve a contact with |F_fric| > mu_stat |F_N| slides instead and
// carries F_fric = mu_kin |F_N| du/|du| on a (minus on b); the cluster is solved again until the
// stuck set is consistent, so every contact still stuck satisfies |F_fric| <= mu_stat |F_N|.
// The kinetic force never exceeds the force that held the contact stuck (Coulomb friction
// cannot reverse a slip; this matters when mu_kin > mu_stat, as in the paper's Fig. 8).
#pragma once

#include <vector>

#include "dynamics/box.h"
#include "dynamics/constraints.h"
#include "dynamics/contacts.h"

namespace flocsim {

// Bound on the re-solves that refine the kinetic-friction direction of sliding contacts (the
// stuck -> sliding changes always terminate: a released contact stays released for the step).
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

// Sliding friction on a: mu_kin |F_N| along `direction` (zero when the direction vanishes),
// capped at `stick_force`, the force that held the contact stuck. A larger force would reverse
// the slip it opposes within the step; at the cap the contact rolls without slipping.
Vec3 kinetic_friction_force(double mu_kin, double F_N, const Vec3& direction,
                            double stick_force);

// Adds the friction force of `c` (c.friction on a at G_a, its opposite on b at G_b).
void add_friction_load(const Contact& c, std::vector<Vec6>& loads);

}  // namespace flocsim
