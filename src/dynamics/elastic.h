// Bending and twisting torques at the joints (Eq. 3; DESIGN §4.3–4.4).
//
// With psi = log(R_eq^T R_i^T R_{i+1}) in the body axes of segment i+1 and
// K = diag(kappa_hard, kappa_easy, kappa_t) (isotropic: kappa_hard = kappa_easy = kappa_b),
// the restoring torque is  -R_{i+1} K psi  on i+1 and  +R_{i+1} K psi  on i; for small
// deviations |Y| = kappa_b (theta - theta_eq) + kappa_t (phi - phi_eq). For pin joints the hard
// component is not elastic: the hinge constraint (Eq. 4) carries it (see constraints.h).
// Energy: U = sum_joints psi^T K psi / 2  [eta0 gammadot b^3].
#pragma once

#include <vector>

#include "model/params.h"
#include "model/state.h"

namespace flocsim {

// Joint stiffness diagonal (e1, e2, e3 of the body frame of segment i+1) of a fiber of class
// `c` [eta0 gammadot b^3].
Vec3 joint_stiffness(const Params& P, const FiberClass& c);
// The largest of each component over the classes: a component with a row at any joint.
Vec3 joint_stiffness(const Params& P);

// Adds the elastic torques of every joint to `torque` (one entry per segment).
void add_bending_torques(const Params& P, const State& s, std::vector<Vec3>& torque);

// Elastic energy of every joint in the state.
double bending_energy(const Params& P, const State& s);

}  // namespace flocsim
