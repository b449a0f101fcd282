#include "dynamics/friction.h"

#include <algorithm>
#include <cmath>

namespace flocsim {

void append_stuck_contact_rows(const Contact& c, const LeesEdwardsBox& box,
                               std::vector<ConstraintRow>& rows) {
  // Orthonormal tangents of the contact plane, chosen from the normal alone (deterministic).
  const Vec3 helper = std::abs(c.n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = c.n.cross(helper).normalized();
  const Vec3 t2 = c.n.cross(t1);
  const Vec3 u_image = box.image_velocity(c.nz);
  for (const Vec3& t : {t1, t2}) {
    ConstraintRow row;
    row.seg_a = c.seg_a;
    row.seg_b = c.seg_b;
    row.J_a.head<3>() = -t;
    row.J_a.tail<3>() = -c.G_a.cross(t);
    row.J_b.head<3>() = t;
    row.J_b.tail<3>() = c.G_b.cross(t);
    row.target = -t.dot(u_image);
    row.relative_compliance = kStuckContactCompliance;
    rows.push_back(row);
  }
}

void append_normal_contact_row(const Contact& c, const LeesEdwardsBox& box, double dt,
                               std::vector<ConstraintRow>& rows) {
  ConstraintRow row;
  row.seg_a = c.seg_a;
  row.seg_b = c.seg_b;
  row.J_a.head<3>() = -c.n;
  row.J_a.tail<3>() = -c.G_a.cross(c.n);
  row.J_b.head<3>() = c.n;
  row.J_b.tail<3>() = c.G_b.cross(c.n);
  row.target = -c.n.dot(box.image_velocity(c.nz));
  row.compliance = 1.0 / (c.k * dt);
  rows.push_back(row);
}

Vec3 static_friction_force(const ConstraintRow& t1, const ConstraintRow& t2, double lambda1,
                           double lambda2) {
  return lambda1 * t1.J_a.head<3>() + lambda2 * t2.J_a.head<3>();
}

double static_friction_limit(double mu_stat, double F_N) {
  return F_N == 0.0 ? 0.0 : mu_stat * std::abs(F_N);  // inf * 0 would be NaN, holding anything
}

Vec3 kinetic_friction_force(double mu_kin, double F_N, const Vec3& direction) {
  const double norm = direction.norm();
  if (mu_kin == 0.0 || norm < 1e-14) return Vec3::Zero();
  return (mu_kin * std::abs(F_N) / norm) * direction;
}

Vec3 kinetic_friction_direction(const Vec3& impending, const Vec3& slip, const Vec3& current) {
  // A slip of round-off size (mu_kin |F_N| = S to ~1e-16) says nothing about the direction.
  return slip.dot(impending) > 0.0 && slip.norm() >= 1e-14 ? slip.normalized() : current;
}

void add_friction_load(const Contact& c, std::vector<Vec6>& loads) {
  loads[c.seg_a].head<3>() += c.friction;
  loads[c.seg_a].tail<3>() += c.G_a.cross(c.friction);
  loads[c.seg_b].head<3>() -= c.friction;
  loads[c.seg_b].tail<3>() -= c.G_b.cross(c.friction);
}

}  // namespace flocsim
