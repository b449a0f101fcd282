#include "dynamics/constraints.h"

#include "dynamics/elastic.h"

namespace flocsim {

namespace {

// Row of J for the velocity of the body point at offset G from the centre, along direction t:
// t . (v + w x G) = t . v + (G x t) . w.
Vec6 point_velocity_row(const Vec3& t, const Vec3& G) {
  Vec6 J;
  J.head<3>() = t;
  J.tail<3>() = G.cross(t);
  return J;
}

}  // namespace

int rows_per_joint(const Params& P) {
  int rows = P.spec.joint == JointType::pin ? 4 : 3;
  if (P.spec.bending == Bending::implicit) {
    const Vec3 K = joint_stiffness(P);
    for (int k = 0; k < 3; ++k) rows += K[k] > 0.0 ? 1 : 0;
  }
  return rows;
}

void write_joint_rows(const Params& P, const State& s, int fiber, double dt, ConstraintRow* out) {
  const double beta_over_dt = P.spec.drift_beta / dt;
  // The fiber's own stiffness; a component that another class has and this one lacks keeps its
  // slot as an empty row (J = 0, lambda = 0), so that every joint has rows_per_joint(P) rows.
  const Vec3 K = joint_stiffness(P, P.fiber(fiber)), K_any = joint_stiffness(P);
  for (int i = s.first_segment(fiber); i + 1 < s.end_segment(fiber); ++i) {
    const Vec3 p_i = axis(s.q[i]), p_n = axis(s.q[i + 1]);
    const Vec3 G_i = P.l * p_i, G_n = -P.l * p_n;  // joint point relative to each centre
    const Vec3 g = s.r[i] + G_i - (s.r[i + 1] + G_n);
    for (int k = 0; k < 3; ++k) {
      const Vec3 t = Vec3::Unit(k);
      ConstraintRow row;
      row.seg_a = i;
      row.seg_b = i + 1;
      row.J_a = point_velocity_row(t, G_i);
      row.J_b = -point_velocity_row(t, G_n);
      row.target = -beta_over_dt * g[k];
      *out++ = row;
    }
    if (P.spec.joint == JointType::pin) {
      const Vec3 e2_i = s.q[i] * Vec3::UnitY();
      const Vec3 n = e2_i.cross(p_n);
      ConstraintRow row;
      row.seg_a = i;
      row.seg_b = i + 1;
      row.J_a.tail<3>() = n;
      row.J_b.tail<3>() = -n;
      row.target = -beta_over_dt * e2_i.dot(p_n);
      *out++ = row;
    }
    if (P.spec.bending == Bending::implicit) {
      for (int k = 0; k < 3; ++k) {
        if (K_any[k] <= 0.0) continue;
        ConstraintRow row;
        row.seg_a = i;
        row.seg_b = i + 1;
        if (K[k] <= 0.0) {
          row.compliance = 1.0;
          *out++ = row;
          continue;
        }
        const Vec3 e_k = s.q[i + 1] * Vec3::Unit(k);
        row.J_a.tail<3>() = -e_k;
        row.J_b.tail<3>() = e_k;
        row.compliance = 1.0 / (K[k] * dt);
        *out++ = row;
      }
    }
  }
}

}  // namespace flocsim
