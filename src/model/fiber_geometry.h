// Fiber equilibrium shapes (DESIGN §4.1, §4.3).
//
// Consecutive frames at rest satisfy R_{i+1} = R_i R_eq with R_eq = Rot(e2, theta_eq) Rot(e3, phi_eq):
// every joint bends by theta_eq about the body e2 axis and turns the next bend plane by phi_eq.
// Joints: r_i + l p_i = r_{i+1} - l p_{i+1} (Eq. 5).
#pragma once

#include "model/params.h"
#include "model/state.h"

namespace flocsim {

// Relative rotation between consecutive segment frames at rest.
Quat equilibrium_rotation(double theta_eq, double phi_eq);

// Appends one fiber at its equilibrium shape: the first segment's frame is `q0`, and the
// fiber is translated so that its centre of mass is `center`.
void append_equilibrium_fiber(const Params& P, const FiberClass& c, const Vec3& center,
                              const Quat& q0, State& s);
// The same for a fiber of the first class ([fiber] of a monodisperse suspension).
void append_equilibrium_fiber(const Params& P, const Vec3& center, const Quat& q0, State& s);

// Rotation vector psi = log(R_eq^T R_i^T R_{i+1}) of the deviation at one joint, in the body
// axes of segment i+1 (equally those of its rest frame R_i R_eq, since R_dev psi = psi).
Vec3 joint_deviation(const Quat& q_i, const Quat& q_next, const Quat& q_eq);

// Rotation vector of a unit quaternion (angle * axis, angle in [0, pi]).
Vec3 rotation_vector(const Quat& q);

// Largest joint gap |r_i + l p_i - r_{i+1} + l p_{i+1}| over all joints [b].
double max_joint_gap(const Params& P, const State& s);

}  // namespace flocsim
