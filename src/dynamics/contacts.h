// Contacts between segments (DESIGN §4.5; paper Sec. 2 and Sec. 3.5).
//
// Gap h = d_min(axis of a, axis of b) - 2b. Contact when h < h_c (0.33 b), between segments of
// different fibers and between non-adjacent segments of one fiber. Normal force on a:
//     F_a = -6 pi l [ F exp(-a h) - A_N exp(-a_A h^2) ] n,   (F = 150, a = 20/b, a_A = 35/b^2)
// n the unit vector from a's closest axis point to b's; -F_a on b. The contact point is midway
// between the two closest surface points; G_a, G_b run from each centre to it.
//
// The normal force is integrated linearly implicitly (DESIGN §9): over a step the gap changes
// by dt n.du, so F_N(h + dt n.du) ~ F_N(h) - k dt n.du with k = -dF_N/dh. The increment is the
// multiplier of a compliant row n.du = -lambda/(k dt) in the solver (friction.h). Explicit, the
// repulsion's rate a F/(6 pi l YA) ~ 1e4 gammadot at h ~ 0 bounds gammadot dt near 2e-4, and
// clusters held by friction press contacts that far; implicit, the step stays stable.
#pragma once

#include <vector>

#include "dynamics/box.h"
#include "model/params.h"
#include "model/state.h"

namespace flocsim {

struct Contact {
  int seg_a = -1, seg_b = -1;
  int nz = 0;           // z images crossed from a to the image of b used
  double h = 0.0;       // surface gap [b]
  Vec3 n;               // unit normal from a to b
  Vec3 G_a, G_b;        // contact point relative to the centres of a and (the image of) b [b]
  double F_N = 0.0;     // normal force, > 0 repulsive: force on a is -F_N n. Before the solve
                        // F_N(h); after it F_N(h) plus the implicit increment.
  double k = 0.0;       // normal stiffness -dF_N/dh [eta0 gammadot b]; > 0 gives an implicit row
  bool stuck = false;   // static friction holds this step
  Vec3 friction = Vec3::Zero();  // friction force on a (static or kinetic); -friction on b
};

// Normal force magnitude at gap h: 6 pi l [F exp(-a h) - A_N exp(-a_A h^2)] [eta0 gammadot b^2].
double normal_force(const Params& P, double h);
// Its stiffness -dF_N/dh = 6 pi l [a F exp(-a h) - 2 a_A h A_N exp(-a_A h^2)].
double normal_stiffness(const Params& P, double h);
// The gap at which a purely repulsive law (A_N = 0) gives the force F_N > 0:
// h = ln(6 pi l F / F_N) / a [b].
double repulsion_gap(const Params& P, double F_N);

}  // namespace flocsim
