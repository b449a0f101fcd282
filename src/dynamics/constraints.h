// Velocity constraint rows of the solver (DESIGN §4.7).
//
// Every row couples two segments a, b:  J_a . V_a + J_b . V_b = target, with V = (v, w).
//  - joint (3 rows, Eq. 5): g = r_i + l p_i - r_{i+1} + l p_{i+1},
//        dg/dt = v_i - l [p_i]x w_i - v_{i+1} - l [p_{i+1}]x w_{i+1},  target = -beta g / dt;
//    the multiplier is the joint force X: +X on i, -X on i+1 (Newton's third law by construction).
//  - pin (1 row, Eq. 4 with theta' = pi/2): g = e2_i . p_{i+1},
//        dg/dt = (e2_i x p_{i+1}) . (w_i - w_{i+1}),  target = -beta g / dt.
//  - stuck contact (2 rows, Eq. 6): t_m . du = 0 for the two tangents t_m of the contact plane,
//        du = v_b + w_b x G_b - v_a - w_a x G_a + (Lees–Edwards image velocity).
//  - normal contact (1 compliant row): n . du = -lambda / (k dt), lambda the implicit increment
//    of the normal force (contacts.h).
//  - implicit bending (1 compliant row per elastic axis e_k of a joint, run.bending = implicit):
//    e_k . (w_{i+1} - w_i) = -lambda / (K_k dt). The explicit torque -R K psi of elastic.h is
//    the torque at the start of the step; since d(psi_k)/dt = e_k . (w_{i+1} - w_i) to first
//    order in psi, lambda = -K_k dt dpsi_k/dt is its increment over the step, so the joint
//    torque is taken at the end of the step (linearly implicit Euler). Explicit torques are
//    stable only for gammadot dt below ~3e-5/S_eff (bench/README.md); these rows remove that
//    limit at the price of up to 3 more rows per joint.
// Rows are plain data so that new kinds (implicit stiffness, later) add rows, not code paths.
#pragma once

#include <vector>

#include "model/params.h"
#include "model/state.h"

namespace flocsim {

struct ConstraintRow {
  int seg_a = -1, seg_b = -1;
  Vec6 J_a = Vec6::Zero(), J_b = Vec6::Zero();
  double target = 0.0;  // required value of J V [b gammadot or gammadot]
  // Relative compliance eps: the row's diagonal of J M J^T is scaled by (1 + eps), i.e. the row
  // holds J V = target - eps (J M J^T)_rr lambda. Stuck contacts use a tiny eps so that
  // redundant rows (fibers touching at several nearly equivalent points) stay solvable.
  double relative_compliance = 0.0;
  // Absolute compliance c: the row holds J V = target - c lambda (a spring integrated
  // implicitly: c = 1/(k dt) for the normal contact rows).
  double compliance = 0.0;
};

// A row that holds nothing: lambda = 0 with the pattern of a row between a and b.
inline ConstraintRow dead_row(int seg_a, int seg_b) {
  ConstraintRow row;
  row.seg_a = seg_a;
  row.seg_b = seg_b;
  row.compliance = 1.0;
  return row;
}
inline bool is_dead(const ConstraintRow& row) {
  return row.compliance == 1.0 && row.relative_compliance == 0.0 && row.J_a.isZero(0.0) &&
         row.J_b.isZero(0.0);
}

// Rows of one fiber's joints, in joint order (rows_per_joint(P) rows each: the 3 position rows,
// the pin row, then the implicit bending rows).
int rows_per_joint(const Params& P);
// Written to out[0 .. rows_per_joint(P) (N_seg - 1)), so that fibers can fill their own slots of
// one array in parallel.
void write_joint_rows(const Params& P, const State& s, int fiber, double dt, ConstraintRow* out);

}  // namespace flocsim
